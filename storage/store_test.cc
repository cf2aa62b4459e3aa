#include "storage/store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/sha256.h"
#include "storage/schema.h"

namespace drc::storage {
namespace {

using ::testing::ElementsAre;
using ::testing::SizeIs;

std::unique_ptr<Store> OpenMemory() {
  absl::StatusOr<std::unique_ptr<Store>> store = Store::Open({.path = ":memory:"});
  EXPECT_TRUE(store.ok()) << store.status();
  return std::move(*store);
}

StepRow MakeStep(const std::string& episode, uint32_t index, bool pedal) {
  StepRow s;
  s.episode_id = episode;
  s.step_index = index;
  s.stamp_ns = 1000 + index;
  s.image_features = {0.5f, -1.25f, static_cast<float>(index)};
  s.gripper_pose = {0.1, 0.2, 0.3, 1, 0, 0, 0};
  s.gripper_opening = 0.7;
  s.policy_action.pose = {0.11, 0.21, 0.31, 0, 1, 0, 0};
  s.policy_action.gripper_opening = 0.4;
  s.offset = {0.01, -0.02, 0.03, 0.1, -0.2, 0.3};
  s.decay_factor = 0.9;
  s.executed_action.pose = {0.12, 0.19, 0.34, 0, 0, 1, 0};
  s.executed_action.gripper_opening = 0.45;
  s.pedal_held = pedal;
  s.mode = pedal ? 2 : 1;
  s.method = 1;
  s.policy_version = "v3";
  s.safety_flags = kSafetySpeedClamped | kSafetyWorkspaceClamped;
  return s;
}

EpisodeStartRow MakeStart(const std::string& id, const std::string& task, int round, int method,
                          int64_t start_ns) {
  EpisodeStartRow e;
  e.episode_id = id;
  e.arm_id = "arm-1";
  e.task = task;
  e.object = "raspberry";
  e.policy_version = "v1";
  e.method = method;
  e.decay_rate = 0.1;
  e.dataset_tag = 2;
  e.round = round;
  e.seed = 42;
  e.start_ns = start_ns;
  e.label = "exp";
  return e;
}

TEST(StoreTest, OpensAtTheCurrentSchemaVersion) {
  auto store = OpenMemory();
  EXPECT_EQ(store->schema_version(), kSchemaVersion);
  EXPECT_EQ(*store->QueryInt("SELECT version FROM schema_version"), kSchemaVersion);
  EXPECT_EQ(*store->IntegrityCheck(), "ok");
}

TEST(StoreTest, StepRoundTripsEveryField) {
  auto store = OpenMemory();
  StepRow step = MakeStep("ep-1", 7, true);
  step.frames.push_back({"top", 320, 240, std::string("\xff\xd8jpegbytes\x00\x01", 13)});
  StepInsertResult r = store->InsertSteps({step});
  ASSERT_EQ(r.inserted, 1u);
  absl::StatusOr<std::vector<StepRow>> back = store->ReadSteps("ep-1", -1, 10, true);
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_THAT(*back, SizeIs(1));
  const StepRow& b = back->front();
  EXPECT_EQ(b.step_index, 7u);
  EXPECT_EQ(b.stamp_ns, 1007);
  EXPECT_THAT(b.image_features, ElementsAre(0.5f, -1.25f, 7.0f));
  EXPECT_DOUBLE_EQ(b.gripper_pose.z_m, 0.3);
  EXPECT_DOUBLE_EQ(b.gripper_opening, 0.7);
  EXPECT_DOUBLE_EQ(b.policy_action.pose.qx, 1);
  EXPECT_DOUBLE_EQ(b.policy_action.gripper_opening, 0.4);
  EXPECT_DOUBLE_EQ(b.offset.rz_rad, 0.3);
  EXPECT_DOUBLE_EQ(b.offset.dy_m, -0.02);
  EXPECT_DOUBLE_EQ(b.decay_factor, 0.9);
  EXPECT_DOUBLE_EQ(b.executed_action.pose.qy, 1);
  EXPECT_DOUBLE_EQ(b.executed_action.gripper_opening, 0.45);
  EXPECT_TRUE(b.pedal_held);
  EXPECT_EQ(b.mode, 2);
  EXPECT_EQ(b.method, 1);
  EXPECT_EQ(b.policy_version, "v3");
  EXPECT_EQ(b.safety_flags, kSafetySpeedClamped | kSafetyWorkspaceClamped);
  ASSERT_THAT(b.frames, SizeIs(1));
  EXPECT_EQ(b.frames[0].camera, "top");
  EXPECT_EQ(b.frames[0].width_px, 320u);
  EXPECT_EQ(b.frames[0].jpeg, step.frames[0].jpeg);
  absl::StatusOr<std::vector<StepRow>> no_images = store->ReadSteps("ep-1", -1, 10, false);
  EXPECT_TRUE(no_images->front().frames.empty());
}

TEST(StoreTest, ImagesCanLiveInFiles) {
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("drc_store_images_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  auto store =
      *Store::Open({.path = ":memory:", .images = ImageStorage::kFiles, .image_dir = dir.string()});
  StepRow step = MakeStep("ep-f", 3, false);
  step.frames.push_back({"wrist", 320, 240, "JPEGDATA"});
  ASSERT_EQ(store->InsertSteps({step}).inserted, 1u);
  EXPECT_TRUE(std::filesystem::exists(dir / "ep-f" / "3_wrist.jpg"));
  auto back = *store->ReadSteps("ep-f", -1, 10, true);
  ASSERT_THAT(back[0].frames, SizeIs(1));
  EXPECT_EQ(back[0].frames[0].jpeg, "JPEGDATA");
  std::filesystem::remove_all(dir);
}

TEST(StoreTest, AStepWhoseFrameFailsIsNotStoredAndItsResendIsNoDuplicate) {
  const std::filesystem::path root =
      std::filesystem::temp_directory_path() / ("drc_store_fail_" + std::to_string(getpid()));
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root);
  // The image directory is a regular file: every frame write fails.
  const std::filesystem::path images = root / "images";
  { std::ofstream(images) << "not a directory"; }
  auto store = *Store::Open({.path = (root / "drc.db").string(),
                             .images = ImageStorage::kFiles,
                             .image_dir = images.string()});
  StepRow good = MakeStep("ep-h", 0, false);
  StepRow with_frame = MakeStep("ep-h", 1, false);
  with_frame.frames.push_back({"wrist", 320, 240, "JPEGDATA"});
  ASSERT_TRUE(store->Begin().ok());
  StepInsertResult first = store->InsertSteps({good, with_frame});
  ASSERT_TRUE(store->Commit().ok());
  EXPECT_EQ(first.inserted, 1u);
  // A passing failure, not a refusal: the arm must keep the step and send it again.
  EXPECT_THAT(first.rejected, SizeIs(0));
  ASSERT_THAT(first.failed, SizeIs(1));
  EXPECT_EQ(first.failed[0].first.step_index, 1u);
  // Neither the step's row nor any frame of it is stored.
  EXPECT_EQ(*store->QueryInt("SELECT COUNT(*) FROM steps WHERE step_index = 1"), 0);
  EXPECT_EQ(*store->QueryInt("SELECT COUNT(*) FROM step_frames"), 0);
  // Once the disk is fixed the resend stores it whole, as a new step, not a duplicate.
  std::filesystem::remove(images);
  StepInsertResult again = store->InsertSteps({with_frame});
  EXPECT_EQ(again.inserted, 1u);
  EXPECT_EQ(again.duplicates, 0u);
  EXPECT_EQ(*store->QueryInt("SELECT COUNT(*) FROM step_frames WHERE step_index = 1"), 1);
  std::filesystem::remove_all(root);
}

TEST(StoreTest, AnArmCannotWriteIntoAnotherArmsEpisode) {
  auto store = OpenMemory();
  EpisodeStartRow start = MakeStart("ep-a", "harvest", 0, 1, 100);
  start.arm_id = "arm-a";
  ASSERT_TRUE(*store->StartEpisode(start));
  StepRow mine = MakeStep("ep-a", 0, false);
  mine.sender_arm_id = "arm-a";
  StepRow theirs = MakeStep("ep-a", 1, false);
  theirs.sender_arm_id = "arm-b";
  StepInsertResult result = store->InsertSteps({mine, theirs});
  EXPECT_EQ(result.inserted, 1u);
  ASSERT_THAT(result.rejected, SizeIs(1));
  EXPECT_THAT(result.rejected[0].second, ::testing::HasSubstr("belongs to arm arm-a"));
  EXPECT_THAT(result.failed, SizeIs(0));
  EXPECT_EQ(*store->QueryInt("SELECT COUNT(*) FROM steps WHERE episode_id = 'ep-a'"), 1);
  // Nor end it, nor take it over with a start of its own.
  EpisodeEndRow end;
  end.episode_id = "ep-a";
  end.score = 0.0;
  EXPECT_EQ(store->EndEpisode(end, "arm-b").status().code(), absl::StatusCode::kPermissionDenied);
  EXPECT_FALSE(store->GetEpisode("ep-a")->ended);
  EpisodeStartRow hijack = start;
  hijack.arm_id = "arm-b";
  EXPECT_EQ(store->StartEpisode(hijack).status().code(), absl::StatusCode::kPermissionDenied);
  EXPECT_EQ(store->GetEpisode("ep-a")->start.arm_id, "arm-a");
  // An episode first named by a step belongs to that step's arm.
  StepRow first = MakeStep("ep-new", 0, false);
  first.sender_arm_id = "arm-b";
  EXPECT_EQ(store->InsertSteps({first}).inserted, 1u);
  EXPECT_EQ(store->GetEpisode("ep-new")->start.arm_id, "arm-b");
  EpisodeStartRow late = MakeStart("ep-new", "harvest", 0, 1, 200);
  late.arm_id = "arm-b";
  EXPECT_TRUE(*store->StartEpisode(late));
  late.arm_id = "arm-a";
  EXPECT_FALSE(store->StartEpisode(late).ok());
  EXPECT_TRUE(*store->EndEpisode(end, "arm-a"));
}

TEST(StoreTest, StepsAreStoredOncePerEpisodeAndIndex) {
  auto store = OpenMemory();
  std::vector<StepRow> first;
  for (uint32_t i = 0; i < 10; ++i) first.push_back(MakeStep("ep-1", i, false));
  StepInsertResult a = store->InsertSteps(first);
  EXPECT_EQ(a.inserted, 10u);
  EXPECT_EQ(a.duplicates, 0u);
  std::vector<StepRow> second;
  for (uint32_t i = 5; i < 15; ++i) second.push_back(MakeStep("ep-1", i, true));
  StepInsertResult b = store->InsertSteps(second);
  EXPECT_EQ(b.inserted, 5u);
  EXPECT_EQ(b.duplicates, 5u);
  // Duplicates are durable too: the arm may drop them from its spool.
  EXPECT_THAT(b.durable, SizeIs(10));
  EXPECT_EQ(*store->QueryInt("SELECT COUNT(*) FROM steps"), 15);
  // The first copy wins.
  EXPECT_EQ(*store->QueryInt("SELECT pedal FROM steps WHERE step_index = 5"), 0);
}

TEST(StoreTest, ReadStepsPagesInOrder) {
  auto store = OpenMemory();
  std::vector<StepRow> steps;
  for (uint32_t i = 0; i < 25; ++i) steps.push_back(MakeStep("ep-1", 24 - i, false));
  ASSERT_TRUE(store->InsertSteps(steps).rejected.empty());
  std::vector<uint32_t> seen;
  int64_t after = -1;
  for (;;) {
    auto page = *store->ReadSteps("ep-1", after, 10, false);
    if (page.empty()) break;
    for (const StepRow& s : page) seen.push_back(s.step_index);
    after = page.back().step_index;
  }
  ASSERT_THAT(seen, SizeIs(25));
  for (uint32_t i = 0; i < 25; ++i) EXPECT_EQ(seen[i], i);
}

TEST(StoreTest, EpisodeStartAndEndAreIdempotent) {
  auto store = OpenMemory();
  EXPECT_TRUE(*store->StartEpisode(MakeStart("ep-1", "harvest", 1, 1, 100)));
  EpisodeStartRow again = MakeStart("ep-1", "wipe", 3, 2, 200);
  EXPECT_FALSE(*store->StartEpisode(again));
  EpisodeEndRow end{"ep-1", 0.5, 40, 12, 900, "partial", "dropped"};
  EXPECT_TRUE(*store->EndEpisode(end, "arm-1"));
  EpisodeEndRow later{"ep-1", 1.0, 41, 13, 950, "success", ""};
  EXPECT_FALSE(*store->EndEpisode(later, "arm-1"));
  EpisodeRow e = *store->GetEpisode("ep-1");
  EXPECT_EQ(e.start.task, "harvest");
  EXPECT_EQ(e.start.round, 1);
  EXPECT_TRUE(e.ended);
  EXPECT_DOUBLE_EQ(e.score, 0.5);
  EXPECT_EQ(e.outcome, "partial");
  EXPECT_EQ(e.failure, "dropped");  // the first end stands, cause included
  EXPECT_EQ(e.reported_step_count, 40u);
  EXPECT_EQ(*store->QueryInt("SELECT COUNT(*) FROM episodes"), 1);
}

TEST(StoreTest, AnEndBeforeItsStartKeepsBoth) {
  auto store = OpenMemory();
  // (The same arm: MakeStart's arm-1. Another arm's start is refused, see below.)
  EXPECT_TRUE(*store->EndEpisode({"ep-2", 1.0, 3, 1, 900, "success"}, "arm-1"));
  EXPECT_TRUE(*store->StartEpisode(MakeStart("ep-2", "wipe", 2, 1, 100)));
  EpisodeRow e = *store->GetEpisode("ep-2");
  EXPECT_EQ(e.start.task, "wipe");
  EXPECT_TRUE(e.ended);
  EXPECT_DOUBLE_EQ(e.score, 1.0);
}

TEST(StoreTest, CountsComeFromTheStoredStepsNotFromTheArm) {
  auto store = OpenMemory();
  ASSERT_TRUE(store->StartEpisode(MakeStart("ep-1", "harvest", 1, 1, 100)).ok());
  std::vector<StepRow> steps;
  for (uint32_t i = 0; i < 8; ++i) steps.push_back(MakeStep("ep-1", i, i < 2));
  ASSERT_TRUE(store->InsertSteps(steps).rejected.empty());
  ASSERT_TRUE(store->EndEpisode({"ep-1", 1.0, 100, 50, 900, "success"}, "arm-1").ok());
  EpisodeRow e = *store->GetEpisode("ep-1");
  EXPECT_EQ(e.step_count, 8u);
  EXPECT_EQ(e.intervention_steps, 2u);
  EXPECT_DOUBLE_EQ(e.intervention_rate(), 0.25);
  EXPECT_EQ(e.reported_step_count, 100u);
  EXPECT_TRUE(absl::IsNotFound(store->GetEpisode("nope").status()));
}

TEST(StoreTest, StepsGetTheirSegmentAndEpisodesCountThem) {
  auto store = OpenMemory();
  ASSERT_TRUE(store->StartEpisode(MakeStart("ep-1", "harvest", 1, 1, 100)).ok());
  std::vector<StepRow> steps;
  for (uint32_t i = 0; i < 10; ++i) {
    StepRow step = MakeStep("ep-1", i, i >= 2 && i < 4);                   // held at 2, 3 (DRC)
    step.decay_factor = i < 2 ? 0.0 : i < 4 ? 1.0 : std::pow(0.5, i - 3);  // >= 0.1 for 4..6
    if (i == 9) {
      step.method = 2;  // an absolute press
      step.pedal_held = true;
    }
    step.segment = 99;  // ignored: the store classifies
    steps.push_back(step);
  }
  ASSERT_TRUE(store->InsertSteps(steps).rejected.empty());
  const EpisodeRow e = *store->GetEpisode("ep-1");
  EXPECT_EQ(e.held_steps, 2u);
  EXPECT_EQ(e.decaying_steps, 3u);
  EXPECT_EQ(e.takeover_steps, 1u);
  EXPECT_EQ(e.intervention_steps, 3u);
  std::vector<int> segments;
  const absl::StatusOr<std::vector<StepRow>> stored = store->ReadSteps("ep-1", -1, 0, false);
  ASSERT_TRUE(stored.ok());
  for (const StepRow& s : *stored) segments.push_back(s.segment);
  EXPECT_THAT(segments, ElementsAre(1, 1, 2, 2, 3, 3, 3, 1, 1, 4));
}

TEST(StoreTest, AnOperatorsMarkWinsOverTheScore) {
  auto store = OpenMemory();
  ASSERT_TRUE(store->StartEpisode(MakeStart("ep-1", "harvest", 1, 1, 100)).ok());
  ASSERT_TRUE(store->StartEpisode(MakeStart("ep-2", "harvest", 1, 1, 200)).ok());
  EXPECT_TRUE(absl::IsFailedPrecondition(store->MarkEpisode("ep-1", "success").status()));
  ASSERT_TRUE(store->EndEpisode({"ep-1", 0.0, 1, 0, 900, "failed"}, "arm-1").ok());
  ASSERT_TRUE(store->EndEpisode({"ep-2", 1.0, 1, 0, 900, "success"}, "arm-1").ok());
  EXPECT_DOUBLE_EQ(store->GetEpisode("ep-1")->outcome_score, 0.0);

  absl::StatusOr<EpisodeRow> marked = store->MarkEpisode("ep-1", "partial");
  ASSERT_TRUE(marked.ok()) << marked.status();
  EXPECT_EQ(marked->operator_outcome, "partial");
  EXPECT_DOUBLE_EQ(marked->outcome_score, 0.5);
  EXPECT_DOUBLE_EQ(marked->score, 0.0);  // the backend's score is kept as it was
  ASSERT_TRUE(store->MarkEpisode("ep-2", "failure").ok());
  EpisodeFilter at_least_half;
  at_least_half.min_outcome_score = 0.5;
  std::vector<std::string> ids;
  const absl::StatusOr<std::vector<EpisodeRow>> listed = store->ListEpisodes(at_least_half, 0, 0);
  ASSERT_TRUE(listed.ok());
  for (const EpisodeRow& e : *listed) ids.push_back(e.start.episode_id);
  EXPECT_THAT(ids, ElementsAre("ep-1"));

  ASSERT_TRUE(store->MarkEpisode("ep-2", "").ok());  // cleared: the score counts again
  EXPECT_DOUBLE_EQ(store->GetEpisode("ep-2")->outcome_score, 1.0);
  EXPECT_TRUE(absl::IsInvalidArgument(store->MarkEpisode("ep-2", "great").status()));
  EXPECT_TRUE(absl::IsNotFound(store->MarkEpisode("nope", "success").status()));
}

TEST(StoreTest, FiltersMatchEveryColumn) {
  auto store = OpenMemory();
  ASSERT_TRUE(store->StartEpisode(MakeStart("a", "harvest", 1, 1, 100)).ok());
  ASSERT_TRUE(store->StartEpisode(MakeStart("b", "harvest", 2, 2, 200)).ok());
  EpisodeStartRow c = MakeStart("c", "wipe", 1, 1, 300);
  c.object = "stain";
  c.dataset_tag = 3;
  c.arm_id = "arm-2";
  c.label = "eval";
  c.policy_version = "v2";
  ASSERT_TRUE(store->StartEpisode(c).ok());
  ASSERT_TRUE(store->EndEpisode({"a", 1.0, 0, 0, 0, "success"}, "arm-1").ok());
  ASSERT_TRUE(store->EndEpisode({"c", 0.5, 0, 0, 0, "partial"}, "arm-2").ok());

  auto ids = [&](const EpisodeFilter& f) {
    std::vector<std::string> out;
    std::vector<EpisodeRow> rows = *store->ListEpisodes(f, 0, 0);
    for (const EpisodeRow& e : rows) out.push_back(e.start.episode_id);
    return out;
  };
  EXPECT_THAT(ids({}), ElementsAre("c", "b", "a"));  // newest first
  EXPECT_THAT(ids({.task = "harvest"}), ElementsAre("b", "a"));
  EXPECT_THAT(ids({.arm_id = "arm-2"}), ElementsAre("c"));
  EXPECT_THAT(ids({.object = "stain"}), ElementsAre("c"));
  EXPECT_THAT(ids({.policy_version = "v2"}), ElementsAre("c"));
  EXPECT_THAT(ids({.method = 2}), ElementsAre("b"));
  EXPECT_THAT(ids({.dataset_tag = 3}), ElementsAre("c"));
  EXPECT_THAT(ids({.round = 1}), ElementsAre("c", "a"));
  EXPECT_THAT(ids({.min_score = 0.75}), ElementsAre("a"));
  EXPECT_THAT(ids({.max_score = 0.75}), ElementsAre("c"));
  EXPECT_THAT(ids({.label = "eval"}), ElementsAre("c"));
  EXPECT_THAT(ids({.ended_only = true}), ElementsAre("c", "a"));
  EXPECT_THAT(ids({.episode_ids = {"a", "b"}}), ElementsAre("b", "a"));
  EXPECT_THAT(ids({.task = "harvest", .round = 2}), ElementsAre("b"));
  // Paging.
  ASSERT_THAT(*store->ListEpisodes({}, 2, 0), SizeIs(2));
  ASSERT_THAT(*store->ListEpisodes({}, 2, 2), SizeIs(1));
  EXPECT_THAT(*store->EpisodeIds(2, "harvest", "", false), ElementsAre("a", "b"));
  EXPECT_THAT(*store->EpisodeIds(2, "harvest", "", true), ElementsAre("a"));
}

TEST(StoreTest, StatsGiveMeanAndSampleStdOfRatesAndMeanScores) {
  auto store = OpenMemory();
  // Three DRC episodes of round 1 with intervention rates 0.1, 0.2, 0.3 (10 steps each).
  for (int e = 0; e < 3; ++e) {
    std::string id = "drc-" + std::to_string(e);
    ASSERT_TRUE(store->StartEpisode(MakeStart(id, "harvest", 1, 1, 100 + e)).ok());
    std::vector<StepRow> steps;
    for (uint32_t i = 0; i < 10; ++i) steps.push_back(MakeStep(id, i, i < uint32_t(e + 1)));
    ASSERT_TRUE(store->InsertSteps(steps).rejected.empty());
    ASSERT_TRUE(
        store->EndEpisode({id, e == 0 ? 1.0 : (e == 1 ? 0.5 : 0.0), 10, 0, 0, ""}, "arm-1").ok());
  }
  // One absolute episode of round 1 with rate 0.5.
  ASSERT_TRUE(store->StartEpisode(MakeStart("abs", "harvest", 1, 2, 200)).ok());
  std::vector<StepRow> steps;
  for (uint32_t i = 0; i < 4; ++i) steps.push_back(MakeStep("abs", i, i < 2));
  ASSERT_TRUE(store->InsertSteps(steps).rejected.empty());

  Stats stats = *store->GetStats({});
  ASSERT_THAT(stats.intervention, SizeIs(2));
  const InterventionStat& drc = stats.intervention[0];
  EXPECT_EQ(drc.method, 1);
  EXPECT_EQ(drc.episodes, 3u);
  EXPECT_NEAR(drc.mean_rate, 0.2, 1e-12);
  EXPECT_NEAR(drc.std_rate, 0.1, 1e-12);
  const InterventionStat& abs = stats.intervention[1];
  EXPECT_EQ(abs.method, 2);
  EXPECT_EQ(abs.episodes, 1u);
  EXPECT_DOUBLE_EQ(abs.mean_rate, 0.5);
  EXPECT_DOUBLE_EQ(abs.std_rate, 0.0);
  // Success over the ended episodes only (the absolute one has not ended).
  ASSERT_THAT(stats.success, SizeIs(1));
  EXPECT_EQ(stats.success[0].trials, 3u);
  EXPECT_DOUBLE_EQ(stats.success[0].mean_score, 0.5);
  EXPECT_DOUBLE_EQ(stats.success[0].full_success_fraction, 1.0 / 3);
  EXPECT_EQ(stats.success[0].policy_version, "v1");
  EXPECT_EQ(stats.success[0].object, "raspberry");
}

TEST(StoreTest, PoliciesAreCheckedVersionedAndListed) {
  auto store = OpenMemory();
  PolicyRow p{.version = "v1",
              .sha256_hex = common::Sha256Hex("weights"),
              .model = "mlp",
              .task = "harvest",
              .created_ns = 5,
              .metrics = {{"final_loss", 0.25}},
              .artifact = "weights"};
  ASSERT_TRUE(store->PutPolicy(p).ok());
  EXPECT_TRUE(absl::IsAlreadyExists(store->PutPolicy(p)));
  PolicyRow bad = p;
  bad.version = "v2";
  bad.sha256_hex = common::Sha256Hex("other");
  EXPECT_TRUE(absl::IsInvalidArgument(store->PutPolicy(bad)));
  PolicyRow v7 = p;
  v7.version = "v7";
  v7.parent_version = "v1";
  v7.created_ns = 6;
  ASSERT_TRUE(store->PutPolicy(v7).ok());
  EXPECT_EQ(*store->MaxPolicyNumber(), 7);
  PolicyRow back = *store->GetPolicy("v7", true);
  EXPECT_EQ(back.artifact, "weights");
  EXPECT_EQ(back.size_bytes, 7u);
  EXPECT_EQ(back.parent_version, "v1");
  EXPECT_DOUBLE_EQ(back.metrics.at("final_loss"), 0.25);
  EXPECT_TRUE(store->GetPolicy("v7", false)->artifact.empty());
  EXPECT_THAT(*store->ListPolicies("harvest"), SizeIs(2));
  EXPECT_THAT(*store->ListPolicies("wipe"), SizeIs(0));
  EXPECT_TRUE(absl::IsNotFound(store->GetPolicy("v9", false).status()));
}

TEST(StoreTest, JobsArmsRolloutAuditAndMetaRoundTrip) {
  auto store = OpenMemory();
  JobRow job{
      .job_id = "job-1", .state = 1, .trigger = "manual", .task = "harvest", .created_ns = 10};
  ASSERT_TRUE(store->PutJob(job).ok());
  job.state = 3;
  job.result_policy_version = "v1";
  ASSERT_TRUE(store->PutJob(job).ok());
  EXPECT_EQ(store->GetJob("job-1")->state, 3);
  EXPECT_THAT(*store->ListJobs(0, 0), SizeIs(1));
  EXPECT_THAT(*store->ListJobs(1, 0), SizeIs(0));

  ASSERT_TRUE(
      store->PutArm({.arm_id = "arm-1", .capabilities = {"sim", "camera_top"}, .decay_rate = 0.1})
          .ok());
  auto arms = *store->ListArms();
  ASSERT_THAT(arms, SizeIs(1));
  EXPECT_THAT(arms[0].capabilities, ElementsAre("sim", "camera_top"));

  ASSERT_TRUE(store->PutRollout({.arm_id = "arm-1", .desired_version = "v2"}).ok());
  EXPECT_EQ(store->ListRollout()->at(0).desired_version, "v2");

  ASSERT_TRUE(store
                  ->AppendAudit(
                      {.stamp_ns = 1, .actor = "alice", .arm_id = "arm-1", .action = "pedal_down"})
                  .ok());
  ASSERT_TRUE(store
                  ->AppendAudit(
                      {.stamp_ns = 2, .actor = "alice", .arm_id = "arm-2", .action = "pedal_down"})
                  .ok());
  EXPECT_THAT(*store->ListAudit("arm-1", 0), SizeIs(1));
  EXPECT_THAT(*store->ListAudit("", 0), SizeIs(2));

  EXPECT_EQ(*store->GetMeta("k", "none"), "none");
  ASSERT_TRUE(store->PutMeta("k", "3").ok());
  EXPECT_EQ(*store->GetMeta("k", "none"), "3");
}

std::string TempDb(const std::string& name) {
  std::filesystem::path p =
      std::filesystem::temp_directory_path() / (name + "_" + std::to_string(getpid()) + ".db");
  std::filesystem::remove(p);
  std::filesystem::remove(p.string() + "-wal");
  std::filesystem::remove(p.string() + "-shm");
  return p.string();
}

TEST(StoreTest, MigratesAVersionOneFileAndKeepsItsRows) {
  std::string path = TempDb("drc_migrate");
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  std::string v1 =
      "CREATE TABLE schema_version (version INTEGER NOT NULL);"
      "INSERT INTO schema_version VALUES (1);" +
      Migrations()[0] +
      "INSERT INTO episodes (episode_id, task, has_start) VALUES ('old', 'wipe', 1);"
      "INSERT INTO steps (episode_id, step_index, stamp_ns, pedal, mode, method, policy_version, "
      "safety_flags, decay) VALUES ('old', 0, 1, 1, 2, 1, 'v1', 0, 1), "
      "('old', 1, 2, 0, 1, 1, 'v1', 0, 0.5), ('old', 2, 3, 0, 1, 1, 'v1', 0, 0.05), "
      "('old', 3, 4, 1, 2, 2, 'v1', 0, 0);";
  ASSERT_EQ(sqlite3_exec(raw, v1.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(raw);

  auto store = Store::Open({.path = path});
  ASSERT_TRUE(store.ok()) << store.status();
  EXPECT_EQ((*store)->schema_version(), kSchemaVersion);
  const EpisodeRow old = *(*store)->GetEpisode("old");
  EXPECT_EQ(old.start.task, "wipe");
  EXPECT_TRUE((*store)->PutMeta("after", "migration").ok());  // the table migration 2 added
  // Migration 3 gave the old steps their segments by the rule new steps get on insert.
  EXPECT_EQ(old.held_steps, 1u);
  EXPECT_EQ(old.decaying_steps, 1u);
  EXPECT_EQ(old.takeover_steps, 1u);
  EXPECT_EQ(*(*store)->QueryInt("SELECT segment FROM steps WHERE step_index = 2"), 1);
  EXPECT_EQ(old.operator_outcome, "");
  store->reset();
  std::filesystem::remove(path);
}

TEST(StoreTest, RefusesAFileFromANewerSchema) {
  std::string path = TempDb("drc_newer");
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  sqlite3_exec(raw,
               "CREATE TABLE schema_version (version INTEGER NOT NULL);"
               "INSERT INTO schema_version VALUES (99);",
               nullptr, nullptr, nullptr);
  sqlite3_close(raw);
  auto store = Store::Open({.path = path});
  EXPECT_TRUE(absl::IsFailedPrecondition(store.status())) << store.status();
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace drc::storage
