// Starts the real drc-policy binary against a fake drc-server (Episodes.ReadSteps and
// Policies.GetPolicyArtifact on 127.0.0.1) and drives it through Trainer.Train.

#include <gmock/gmock.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/child_process.h"
#include "common/sha256.h"
#include "drc/v1/episodes.grpc.pb.h"
#include "drc/v1/policies.grpc.pb.h"
#include "drc/v1/trainer.grpc.pb.h"
#include "policy_service/artifact.h"
#include "policy_service/learned_policy.h"
#include "policy_service/synthetic_demos.h"
#include "proto/convert.h"

namespace drc::policy {
namespace {

constexpr char kToken[] = "trainer-secret";

using convert::ToProto;

bool Authorized(grpc::ServerContext* context) {
  const auto& metadata = context->client_metadata();
  auto found = metadata.find("authorization");
  return found != metadata.end() &&
         std::string(found->second.data(), found->second.size()) == std::string("Bearer ") + kToken;
}

// The parts of drc-server the trainer talks to, serving synthetic reaching episodes.
class FakeServer final : public v1::Episodes::Service, public v1::Policies::Service {
 public:
  FakeServer() {
    for (const TrainingEpisode& e : MakeEpisodes(ReachingTask{}, 6, 300))
      episodes_[e.episode_id] = e;
  }

  grpc::Status ReadSteps(grpc::ServerContext* context, const v1::ReadStepsRequest* request,
                         grpc::ServerWriter<v1::StepBatch>* writer) override {
    if (!Authorized(context)) return {grpc::StatusCode::UNAUTHENTICATED, "bad token"};
    ++read_calls;
    const uint32_t batch_size = request->batch_size() == 0 ? 512 : request->batch_size();
    v1::StepBatch batch;
    for (const std::string& id : request->episode_ids()) {
      auto found = episodes_.find(id);
      if (found == episodes_.end()) return {grpc::StatusCode::NOT_FOUND, "no episode " + id};
      for (size_t i = 0; i < found->second.steps.size(); ++i) {
        const TrainingStep& step = found->second.steps[i];
        v1::StepRecord* record = batch.add_steps();
        record->set_episode_id(id);
        record->set_step_index(i);
        v1::Observation* o = record->mutable_observation();
        for (int f = 0; f < step.observation.feature_count; ++f) {
          o->add_image_features(step.observation.image_features[f]);
        }
        ToProto(step.observation.gripper_pose, o->mutable_gripper_pose());
        o->set_gripper_opening(step.observation.gripper_opening);
        // The policy's own action differs from the executed one: training must use the latter.
        ToProto(core::Pose::Identity(), record->mutable_policy_action()->mutable_pose());
        ToProto(step.executed_action.pose, record->mutable_executed_action()->mutable_pose());
        record->mutable_executed_action()->set_gripper_opening(
            step.executed_action.gripper_opening);
        // An operator's DRC press on steps 10..19 of every episode (what a corrected episode
        // records; demonstrations are used whole whatever they carry).
        record->set_method(v1::CORRECTION_METHOD_DRC);
        record->set_pedal_held(i >= 10 && i < 20);
        record->set_decay_factor(i >= 10 && i < 20 ? 1.0 : 0.0);
        if (i >= 10 && i < 20) record->mutable_offset()->set_dx_m(0.002 * (i - 9));
        if (static_cast<uint32_t>(batch.steps_size()) == batch_size) {
          writer->Write(batch);
          batch.clear_steps();
        }
      }
    }
    if (batch.steps_size() > 0) writer->Write(batch);
    return grpc::Status::OK;
  }

  grpc::Status GetPolicyArtifact(grpc::ServerContext* context,
                                 const v1::GetPolicyArtifactRequest* request,
                                 grpc::ServerWriter<v1::ArtifactChunk>* writer) override {
    if (!Authorized(context)) return {grpc::StatusCode::UNAUTHENTICATED, "bad token"};
    ++artifact_calls;
    std::string bytes;
    {
      std::lock_guard lock(mutex_);
      auto found = artifacts_.find(request->version());
      if (found == artifacts_.end()) {
        return {grpc::StatusCode::NOT_FOUND, "no policy " + request->version()};
      }
      bytes = found->second;
    }
    // Small chunks, to exercise reassembly.
    constexpr size_t kChunk = 4096;
    for (size_t offset = 0; offset < bytes.size(); offset += kChunk) {
      v1::ArtifactChunk chunk;
      chunk.set_offset(offset);
      chunk.set_data(bytes.substr(offset, kChunk));
      chunk.set_total_bytes(bytes.size());
      chunk.set_sha256_hex(common::Sha256Hex(bytes));
      chunk.set_last(offset + kChunk >= bytes.size());
      writer->Write(chunk);
    }
    return grpc::Status::OK;
  }

  void StoreArtifact(const std::string& version, std::string bytes) {
    std::lock_guard lock(mutex_);
    artifacts_[version] = std::move(bytes);
  }

  std::atomic<int> read_calls{0};
  std::atomic<int> artifact_calls{0};

 private:
  std::map<std::string, TrainingEpisode> episodes_;
  std::mutex mutex_;
  std::map<std::string, std::string> artifacts_;
};

// The drc-policy process, stopped with SIGTERM when destroyed.
class TrainerProcess {
 public:
  TrainerProcess(const std::string& server_address, const std::string& token,
                 const std::string& listen = "127.0.0.1:0", std::vector<std::string> extra = {}) {
    std::vector<std::string> argv = {
        DRC_POLICY_BINARY, "--listen", listen,      "--server", server_address,
        "--token",         token,      "--threads", "1"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    absl::StatusOr<common::ChildProcess> child = common::ChildProcess::StartCapturingStdout(argv);
    if (!child.ok()) return;
    child_.emplace(std::move(*child));
    address_ = child_->ReadListeningAddress(20.0);
  }

  const std::string& address() const { return address_; }
  bool Alive() { return child_ && child_->Running(); }
  // The exit code once the process has ended within `timeout_s`; -1 if it is still running.
  int ExitCode(double timeout_s) { return child_ ? child_->WaitFor(timeout_s).value_or(-1) : -1; }

 private:
  std::optional<common::ChildProcess> child_;
  std::string address_;
};

struct TrainOutcome {
  grpc::Status status;
  std::vector<v1::TrainingProgress> progress;
  std::string artifact;
  std::string sha256_hex;
  bool saw_last = false;
};

class TrainerBinaryTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fake_ = new FakeServer();
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &fake_port_);
    builder.RegisterService(static_cast<v1::Episodes::Service*>(fake_));
    builder.RegisterService(static_cast<v1::Policies::Service*>(fake_));
    server_ = builder.BuildAndStart().release();
    trainer_ = new TrainerProcess("127.0.0.1:" + std::to_string(fake_port_), kToken);
  }
  static void TearDownTestSuite() {
    delete trainer_;
    server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(1));
    delete server_;
    delete fake_;
  }

  void SetUp() override {
    ASSERT_GT(fake_port_, 0);
    ASSERT_FALSE(trainer_->address().empty()) << "drc-policy did not report its port";
    stub_ = v1::Trainer::NewStub(
        grpc::CreateChannel(trainer_->address(), grpc::InsecureChannelCredentials()));
  }

  static v1::TrainRequest Request(const std::string& version, int epochs) {
    v1::TrainRequest request;
    request.set_job_id("job-" + version);
    request.set_version(version);
    request.set_task("reach");
    for (int i = 0; i < 4; ++i)
      request.mutable_dataset()->add_demo_episode_ids("reach-" + std::to_string(300 + i));
    request.mutable_config()->set_model("diffusion");
    request.mutable_config()->set_epochs(epochs);
    request.mutable_config()->set_batch_size(64);
    request.mutable_config()->set_seed(5);
    return request;
  }

  TrainOutcome Train(const v1::TrainRequest& request, grpc::ClientContext* context = nullptr) {
    grpc::ClientContext own;
    if (context == nullptr) context = &own;
    context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
    TrainOutcome outcome;
    auto reader = stub_->Train(context, request);
    v1::TrainUpdate update;
    while (reader->Read(&update)) {
      if (update.has_progress()) {
        outcome.progress.push_back(update.progress());
      } else {
        EXPECT_EQ(update.artifact().offset(), outcome.artifact.size());
        EXPECT_LE(update.artifact().data().size(), 1u << 20);
        outcome.artifact += update.artifact().data();
        outcome.sha256_hex = update.artifact().sha256_hex();
        outcome.saw_last = update.artifact().last();
      }
    }
    outcome.status = reader->Finish();
    return outcome;
  }

  static ExpectedSpec Spec(const std::string& version) {
    ExpectedSpec spec;
    spec.image_feature_count = ReachingTask{}.feature_count;
    spec.model = "diffusion";
    spec.version = version;
    return spec;
  }

  static inline FakeServer* fake_ = nullptr;
  static inline int fake_port_ = 0;
  static inline grpc::Server* server_ = nullptr;
  static inline TrainerProcess* trainer_ = nullptr;
  std::unique_ptr<v1::Trainer::Stub> stub_;
};

TEST_F(TrainerBinaryTest, TrainStreamsProgressThenALoadableArtifact) {
  const TrainOutcome outcome = Train(Request("v1", 20));
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_FALSE(outcome.progress.empty());
  EXPECT_EQ(outcome.progress.front().epoch(), 1u);
  EXPECT_EQ(outcome.progress.back().epoch(), 20u);
  EXPECT_EQ(outcome.progress.back().total_epochs(), 20u);
  EXPECT_TRUE(outcome.saw_last);
  EXPECT_EQ(common::Sha256Hex(outcome.artifact), outcome.sha256_hex);
  absl::StatusOr<std::unique_ptr<Policy>> policy = LoadPolicy(outcome.artifact, Spec("v1"));
  ASSERT_TRUE(policy.ok()) << policy.status();
  EXPECT_EQ((*policy)->version(), "v1");
  absl::StatusOr<Artifact> artifact = DecodeArtifact(outcome.artifact);
  ASSERT_TRUE(artifact.ok());
  EXPECT_EQ(artifact->metadata.demo_episode_ids.size(), 4u);
  EXPECT_EQ(artifact->metadata.job_id, "job-v1");
  EXPECT_EQ(artifact->metadata.train_samples, 4 * ReachingTask{}.steps);
  // Trained on the executed actions: the identity "policy actions" the fake sends would put the
  // targets at the origin; the learned chunk heads for the target instead.
  std::mt19937_64 rng(1);
  core::GripperAction state;
  state.pose.translation_m = ReachingTask{}.Start(300);
  auto episode = (*policy)->NewEpisode(1);
  absl::StatusOr<core::ActionChunk> chunk =
      (*policy)->Infer(ReachingTask{}.Observe(300, state, rng), *episode);
  ASSERT_TRUE(chunk.ok());
  EXPECT_GT(chunk->actions[15].pose.translation_m.norm(), 0.1);

  // A second job warm-starts from v1, fetched from the server.
  fake_->StoreArtifact("v1", outcome.artifact);
  v1::TrainRequest update = Request("v2", 3);
  update.set_parent_version("v1");
  update.mutable_dataset()->add_corrected_episode_ids("reach-305");
  const int fetches = fake_->artifact_calls;
  const TrainOutcome child = Train(update);
  ASSERT_TRUE(child.status.ok()) << child.status.error_message();
  EXPECT_EQ(fake_->artifact_calls, fetches + 1);
  absl::StatusOr<Artifact> child_artifact = DecodeArtifact(child.artifact);
  ASSERT_TRUE(child_artifact.ok());
  EXPECT_EQ(child_artifact->metadata.parent_version, "v1");
  EXPECT_EQ(child_artifact->metadata.corrected_episode_ids, std::vector<std::string>{"reach-305"});
  EXPECT_TRUE(LoadPolicy(child.artifact, Spec("v2")).ok());
  // The default selection samples the corrected episode's 10 held steps only; a whole-episode
  // selection samples all of them.
  const int64_t demo_samples = 4 * ReachingTask{}.steps;
  EXPECT_EQ(child_artifact->metadata.train_samples, demo_samples + 10);
  update.mutable_config()->mutable_corrections()->set_steps(
      v1::CorrectionSelection::STEPS_WHOLE_EPISODE);
  update.set_version("v3");
  const TrainOutcome whole = Train(update);
  ASSERT_TRUE(whole.status.ok()) << whole.status.error_message();
  EXPECT_EQ(DecodeArtifact(whole.artifact)->metadata.train_samples,
            demo_samples + ReachingTask{}.steps);
  // Excluding 4 steps before each press leaves out the policy's own steps 6..9.
  update.mutable_config()->mutable_corrections()->set_exclude_before_press_steps(4);
  update.set_version("v3-excluded");
  const TrainOutcome excluded = Train(update);
  ASSERT_TRUE(excluded.status.ok()) << excluded.status.error_message();
  EXPECT_EQ(DecodeArtifact(excluded.artifact)->metadata.train_samples,
            demo_samples + ReachingTask{}.steps - 4);
  // Relabelling those 4 with the press's offset (read from the records) keeps every sample but
  // changes what they teach; training is deterministic, so the same data would give the same
  // loss curve as the whole-episode job's.
  update.mutable_config()->mutable_corrections()->clear_exclude_before_press_steps();
  update.mutable_config()->mutable_corrections()->set_relabel_before_press_steps(4);
  update.set_version("v3-relabelled");
  const TrainOutcome relabelled = Train(update);
  ASSERT_TRUE(relabelled.status.ok()) << relabelled.status.error_message();
  absl::StatusOr<Artifact> relabelled_artifact = DecodeArtifact(relabelled.artifact);
  ASSERT_TRUE(relabelled_artifact.ok());
  EXPECT_EQ(relabelled_artifact->metadata.train_samples, demo_samples + ReachingTask{}.steps);
  EXPECT_NE(relabelled_artifact->metadata.loss_curve,
            DecodeArtifact(whole.artifact)->metadata.loss_curve);
}

TEST_F(TrainerBinaryTest, ABusyPortOrAnAddressWithoutAPortIsRefused) {
  const std::string server = "127.0.0.1:" + std::to_string(fake_port_);
  // Another drc-policy on the suite's trainer's port exits at once instead of sharing it.
  TrainerProcess second(server, kToken, trainer_->address());
  EXPECT_TRUE(second.address().empty());
  EXPECT_NE(second.ExitCode(10.0), 0);
  TrainerProcess no_port(server, kToken, "127.0.0.1");
  EXPECT_TRUE(no_port.address().empty());
  EXPECT_NE(no_port.ExitCode(10.0), 0);
  EXPECT_TRUE(trainer_->Alive());
}

TEST_F(TrainerBinaryTest, BadJobsFailWithTheRightCode) {
  v1::TrainRequest empty = Request("v3", 2);
  empty.mutable_dataset()->clear_demo_episode_ids();
  EXPECT_EQ(Train(empty).status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);

  v1::TrainRequest orphan = Request("v4", 2);
  orphan.set_parent_version("v-unknown");
  EXPECT_EQ(Train(orphan).status.error_code(), grpc::StatusCode::NOT_FOUND);

  v1::TrainRequest unknown = Request("v5", 2);
  unknown.mutable_dataset()->add_demo_episode_ids("no-such-episode");
  EXPECT_EQ(Train(unknown).status.error_code(), grpc::StatusCode::NOT_FOUND);

  v1::TrainRequest images = Request("v6", 2);
  images.mutable_config()->set_use_images(true);
  EXPECT_EQ(Train(images).status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(TrainerBinaryTest, ATrainerWithTheWrongTokenIsRefusedByTheServer) {
  TrainerProcess impostor("127.0.0.1:" + std::to_string(fake_port_), "wrong");
  ASSERT_FALSE(impostor.address().empty());
  auto stub = v1::Trainer::NewStub(
      grpc::CreateChannel(impostor.address(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  auto reader = stub->Train(&context, Request("v7", 2));
  v1::TrainUpdate update;
  while (reader->Read(&update)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::UNAUTHENTICATED);
}

// drc-server presents its --trainer-token; a trainer with --accept-token takes no job without it.
TEST_F(TrainerBinaryTest, ACallerWithoutTheAcceptTokenIsRefused) {
  TrainerProcess guarded("127.0.0.1:" + std::to_string(fake_port_), kToken, "127.0.0.1:0",
                         {"--accept-token", "hub-to-trainer"});
  ASSERT_FALSE(guarded.address().empty());
  auto stub = v1::Trainer::NewStub(
      grpc::CreateChannel(guarded.address(), grpc::InsecureChannelCredentials()));
  auto call = [&](const std::string& token) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    if (!token.empty()) context.AddMetadata("authorization", "Bearer " + token);
    v1::TrainRequest empty = Request("v8", 2);
    empty.mutable_dataset()->clear_demo_episode_ids();
    auto reader = stub->Train(&context, empty);
    v1::TrainUpdate update;
    while (reader->Read(&update)) {
    }
    return reader->Finish();
  };
  const grpc::Status anonymous = call("");
  EXPECT_EQ(anonymous.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_THAT(anonymous.error_message(), ::testing::HasSubstr("--accept-token"));
  EXPECT_EQ(call("guess").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  // The right token gets past the check to the job's own error (its dataset is empty).
  EXPECT_EQ(call("hub-to-trainer").error_code(), grpc::StatusCode::FAILED_PRECONDITION);
}

TEST_F(TrainerBinaryTest, CancellingTheCallStopsTrainingWithinASecond) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
  auto reader = stub_->Train(&context, Request("v8", 100000));
  v1::TrainUpdate update;
  ASSERT_TRUE(reader->Read(&update));  // Training has started.
  ASSERT_TRUE(update.has_progress());
  const auto cancelled_at = std::chrono::steady_clock::now();
  context.TryCancel();
  while (reader->Read(&update)) {
    EXPECT_FALSE(update.has_artifact());
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  // The trainer takes one job at a time, so a new job is accepted only once the old one has
  // stopped.
  grpc::StatusCode code = grpc::StatusCode::RESOURCE_EXHAUSTED;
  TrainOutcome next;
  while (code == grpc::StatusCode::RESOURCE_EXHAUSTED &&
         std::chrono::steady_clock::now() - cancelled_at < std::chrono::seconds(5)) {
    next = Train(Request("v9", 1));
    code = next.status.error_code();
    if (code == grpc::StatusCode::RESOURCE_EXHAUSTED) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  const double stopped_after_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - cancelled_at).count();
  EXPECT_EQ(code, grpc::StatusCode::OK) << next.status.error_message();
  // The new job itself (fetch + 1 epoch) is part of this time.
  EXPECT_LT(stopped_after_s, 1.5);
  EXPECT_TRUE(trainer_->Alive());
}

}  // namespace
}  // namespace drc::policy
