#include "operator_console/format.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace drc::console {
namespace {

using ::testing::HasSubstr;

TEST(TableTest, PadsColumnsToTheWidestCell) {
  Table table({"A", "LONG HEADER"});
  table.AddRow({"wide cell", "x"});
  table.AddRow({"y"});
  EXPECT_EQ(table.Render(),
            "A          LONG HEADER\n"
            "wide cell  x\n"
            "y\n");
}

TEST(TableTest, CountsUtf8AsOneColumn) {
  Table table({"RATE", "N"});
  table.AddRow({MeanStd(0.25, 0.05), "3"});
  EXPECT_EQ(table.Render(),
            "RATE           N\n"
            "0.250 ± 0.050  3\n");
}

TEST(FormatTest, ScoreTextShowsRunningEpisodesAsDash) {
  EXPECT_EQ(ScoreText(-1.0), "-");
  EXPECT_EQ(ScoreText(0.5), "0.50");
}

v1::EpisodeSummary Episode() {
  v1::EpisodeSummary e;
  e.set_episode_id("a1-00ff-3");
  e.set_arm_id("a1");
  e.set_task("harvest");
  e.set_object("raspberry");
  e.set_policy_version("v2");
  e.set_method(v1::CORRECTION_METHOD_ABSOLUTE);
  e.set_dataset_tag(v1::DATASET_TAG_CORRECTED);
  e.set_round(2);
  e.set_seed(17);
  e.set_score(0.5);
  e.set_outcome("partial");
  e.set_step_count(200);
  e.set_intervention_steps(30);
  e.set_intervention_rate(0.15);
  e.set_ended(true);
  return e;
}

TEST(FormatTest, EpisodeJsonUsesTheConsolesWords) {
  const nlohmann::json json = EpisodeJson(Episode());
  EXPECT_EQ(json["episode_id"], "a1-00ff-3");
  EXPECT_EQ(json["method"], "absolute");
  EXPECT_EQ(json["dataset_tag"], "corrected");
  EXPECT_EQ(json["round"], 2);
  EXPECT_EQ(json["seed"], 17u);
  EXPECT_EQ(json["intervention_steps"], 30u);
  EXPECT_DOUBLE_EQ(json["intervention_rate"].get<double>(), 0.15);
  EXPECT_EQ(json["ended"], true);
}

TEST(FormatTest, EpisodesTableHasOneRowPerEpisode) {
  v1::EpisodeSummary running = Episode();
  running.set_episode_id("a1-00ff-4");
  running.set_ended(false);
  running.set_score(-1);
  const std::string text = EpisodesTable({Episode(), running});
  EXPECT_THAT(text, HasSubstr("a1-00ff-3"));
  EXPECT_THAT(text, HasSubstr("partial"));
  EXPECT_THAT(text, HasSubstr("running"));
  EXPECT_THAT(text, HasSubstr("0.150"));
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3);
}

TEST(FormatTest, StatsTextAndJson) {
  v1::GetStatsResponse stats;
  v1::InterventionStat* i = stats.add_intervention();
  i->set_task("harvest");
  i->set_round(1);
  i->set_method(v1::CORRECTION_METHOD_DRC);
  i->set_episodes(10);
  i->set_mean_rate(0.123);
  i->set_std_rate(0.045);
  v1::SuccessStat* s = stats.add_success();
  s->set_task("harvest");
  s->set_policy_version("v3");
  s->set_object("green_tomato");
  s->set_trials(20);
  s->set_mean_score(0.775);
  s->set_full_success_fraction(0.7);
  const std::string text = StatsText(stats);
  EXPECT_THAT(text, HasSubstr("0.123 ± 0.045"));
  EXPECT_THAT(text, HasSubstr("green_tomato"));
  EXPECT_THAT(text, HasSubstr("0.775"));
  EXPECT_THAT(text, HasSubstr("14/20 [0.48, 0.85]"));  // 70 % of 20, its Wilson interval
  const nlohmann::json json = StatsJson(stats);
  EXPECT_EQ(json["intervention"][0]["method"], "drc");
  EXPECT_EQ(json["intervention"][0]["episodes"], 10u);
  EXPECT_DOUBLE_EQ(json["intervention"][0]["std_rate"].get<double>(), 0.045);
  EXPECT_EQ(json["success"][0]["policy_version"], "v3");
  EXPECT_DOUBLE_EQ(json["success"][0]["mean_score"].get<double>(), 0.775);
  EXPECT_EQ(json["success"][0]["full_successes"], 14);
  EXPECT_NEAR(json["success"][0]["full_success_ci95"][0].get<double>(), 0.4810, 1e-4);
}

TEST(FormatTest, ArmsTableAndJson) {
  v1::ArmState arm;
  arm.set_arm_id("a1");
  arm.set_connected(true);
  arm.set_task("wipe");
  arm.set_policy_version("v1");
  arm.set_pending_policy_version("v2");
  arm.set_needs_attention(0.9);
  arm.add_attention_reasons("sim: failing in erase");
  arm.mutable_parameters()->set_method(v1::CORRECTION_METHOD_DRC);
  arm.mutable_parameters()->set_decay_rate(0.05);
  arm.mutable_parameters()->set_motion_scale(1.0);
  arm.mutable_telemetry()->set_mode(v1::ARM_MODE_CORRECTING);
  arm.mutable_telemetry()->set_last_score(-1);
  const std::string text = ArmsTable({arm});
  EXPECT_THAT(text, HasSubstr("connected"));
  EXPECT_THAT(text, HasSubstr("correcting"));
  EXPECT_THAT(text, HasSubstr("v1 (→v2)"));
  const nlohmann::json json = ArmsJson({arm});
  ASSERT_EQ(json.size(), 1u);
  EXPECT_EQ(json[0]["mode"], "correcting");
  EXPECT_EQ(json[0]["method"], "drc");
  EXPECT_EQ(json[0]["attention_reasons"][0], "sim: failing in erase");
  EXPECT_FALSE(json[0].contains("ground_truth"));
}

TEST(FormatTest, EpisodeDetailWithSteps) {
  v1::GetEpisodeResponse response;
  *response.mutable_episode() = Episode();
  for (int i = 0; i < 3; ++i) {
    v1::StepRecord* step = response.add_steps();
    step->set_episode_id("a1-00ff-3");
    step->set_step_index(i);
    step->set_pedal_held(i == 1);
    step->mutable_offset()->set_dx_m(0.004);
  }
  const std::string text = EpisodeDetailText(response, true);
  EXPECT_THAT(text, HasSubstr("30 with the pedal held"));
  EXPECT_THAT(text, HasSubstr("held"));
  EXPECT_THAT(text, HasSubstr("4.0"));
  const nlohmann::json json = EpisodeDetailJson(response, true);
  ASSERT_EQ(json["steps"].size(), 3u);
  EXPECT_EQ(json["steps"][1]["pedal_held"], true);
  EXPECT_FALSE(EpisodeDetailJson(response, false).contains("steps"));
}

TEST(FormatTest, JobsAndPolicies) {
  v1::TrainingJob job;
  job.set_job_id("j7");
  job.set_state(v1::JOB_STATE_RUNNING);
  job.mutable_progress()->set_epoch(10);
  job.mutable_progress()->set_total_epochs(500);
  job.mutable_progress()->set_loss(0.0123);
  EXPECT_THAT(JobLine(job), HasSubstr("job j7 running epoch 10/500 loss 0.0123"));
  EXPECT_EQ(JobJson(job)["state"], "running");
  EXPECT_THAT(JobsTable({job}), HasSubstr("10/500"));

  v1::ListPoliciesResponse policies;
  v1::PolicyInfo* p = policies.add_policies();
  p->set_version("v3");
  p->set_parent_version("v2");
  p->set_model("diffusion");
  (*p->mutable_metrics())["final_loss"] = 0.02;
  p->add_arms("a1");
  v1::ArmRollout* r = policies.add_rollout();
  r->set_arm_id("a2");
  r->set_acked_version("v2");
  r->set_pending_version("v3");
  const std::string text = PoliciesText(policies);
  EXPECT_THAT(text, HasSubstr("diffusion"));
  EXPECT_THAT(text, HasSubstr("0.02"));
  const nlohmann::json json = PoliciesJson(policies);
  EXPECT_EQ(json["policies"][0]["arms"][0], "a1");
  EXPECT_EQ(json["rollout"][0]["pending_version"], "v3");
}

TEST(FormatTest, DeployNamesTheRequestedArmsItCouldNotReachNow) {
  v1::DeployResponse response;
  response.add_arm_ids("a1");
  const std::string text = DeployText("deploy of v3", response, {"a1", "t1"});
  EXPECT_NE(text.find("deploy of v3 started on 1 arm(s): a1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("not connected now: t1 (each gets it when it reconnects)"), std::string::npos)
      << text;
  EXPECT_EQ(DeployJson(response, {"a1", "t1"})["waiting_for_reconnect"],
            nlohmann::json::array({"t1"}));
  // Every arm of the task (none named): nothing to say about the others.
  EXPECT_EQ(DeployText("deploy of v3", response, {}).find("not connected"), std::string::npos);
  EXPECT_TRUE(DeployJson(response, {})["waiting_for_reconnect"].empty());
}

}  // namespace
}  // namespace drc::console
