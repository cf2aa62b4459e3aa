#include "operator_console/episode_runner.h"

#include <gtest/gtest.h>

namespace drc::console {
namespace {

constexpr int64_t kSecond = 1'000'000'000;

v1::ArmsView View(const std::string& arm_id, const std::string& episode_id, uint32_t step,
                  int64_t stamp_ns, double last_score = -1.0) {
  v1::ArmsView view;
  v1::ArmState* arm = view.add_arms();
  arm->set_arm_id(arm_id);
  arm->set_connected(true);
  arm->mutable_telemetry()->set_episode_id(episode_id);
  arm->mutable_telemetry()->set_episode_step(step);
  arm->mutable_telemetry()->set_stamp_ns(stamp_ns);
  arm->mutable_telemetry()->set_last_score(last_score);
  return view;
}

TEST(EpisodeRunnerTest, StartsEpisodesOneAfterAnotherWithIncreasingSeeds) {
  EpisodePlan plan;
  plan.episodes = 2;
  plan.method = v1::CORRECTION_METHOD_ABSOLUTE;
  plan.seed = 40;
  plan.round = 3;
  plan.dataset_tag = v1::DATASET_TAG_CORRECTED;
  plan.decay_rate = 0.1;
  EpisodeRunner runner(plan, {"a1"}, 0.1, 10.0);

  auto commands = runner.OnView(View("a1", "", 0, 0), 0);
  ASSERT_EQ(commands.size(), 1u);
  const v1::EpisodeCommand& e = commands[0].episode();
  EXPECT_EQ(commands[0].arm_id(), "a1");
  EXPECT_EQ(e.command(), v1::EpisodeCommand::COMMAND_START);
  EXPECT_EQ(e.seed(), 40u);
  EXPECT_EQ(e.method(), v1::CORRECTION_METHOD_ABSOLUTE);
  EXPECT_EQ(e.round(), 3);
  EXPECT_EQ(e.dataset_tag(), v1::DATASET_TAG_CORRECTED);
  EXPECT_EQ(e.decay_rate(), 0.1);
  runner.CommandResult("a1", absl::OkStatus(), 0);
  // Nothing more while the START is pending.
  EXPECT_TRUE(runner.OnView(View("a1", "", 0, kSecond), kSecond).empty());

  // Step 20 at 10x with 0.1 s periods: started 0.2 s before the stamp.
  EXPECT_TRUE(runner.OnView(View("a1", "ep1", 20, 5 * kSecond), 5 * kSecond).empty());
  EXPECT_EQ(runner.RunningEpisode("a1"), "ep1");
  ASSERT_TRUE(runner.first_start_wall_ns());
  EXPECT_EQ(*runner.first_start_wall_ns(), 5 * kSecond - kSecond / 5);
  EXPECT_TRUE(runner.OnView(View("a1", "ep1", 300, 8 * kSecond), 8 * kSecond).empty());

  // One telemetry sample without the id while the arm still runs is not the end.
  v1::ArmsView between = View("a1", "", 0, 8 * kSecond);
  between.mutable_arms(0)->mutable_telemetry()->set_mode(v1::ARM_MODE_AUTONOMOUS);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(runner.OnView(between, 8 * kSecond).empty());
  EXPECT_TRUE(runner.TakeEnded().empty());
  EXPECT_TRUE(runner.OnView(View("a1", "ep1", 301, 8 * kSecond), 8 * kSecond).empty());
  // Ended: the id stays away while the arm holds; the next episode starts with the next seed.
  for (int i = 0; i < 3; ++i) {
    commands = runner.OnView(View("a1", "", 0, 9 * kSecond, 1.0), 9 * kSecond);
    EXPECT_TRUE(commands.empty());
  }
  std::vector<EndedEpisode> ended = runner.TakeEnded();
  ASSERT_EQ(ended.size(), 1u);
  EXPECT_EQ(ended[0].episode_id, "ep1");
  EXPECT_EQ(ended[0].seed, 40u);
  EXPECT_EQ(ended[0].last_score, 1.0);
  commands = runner.OnView(View("a1", "", 0, 9 * kSecond, 1.0), 9 * kSecond);
  ASSERT_EQ(commands.size(), 1u);
  EXPECT_EQ(commands[0].episode().seed(), 41u);
  runner.CommandResult("a1", absl::OkStatus(), 9 * kSecond);
  EXPECT_FALSE(runner.Done());
  runner.OnView(View("a1", "ep2", 1, 10 * kSecond), 10 * kSecond);
  // An episode id replaced by another (a START from someone else) also ends it.
  runner.OnView(View("a1", "other", 1, 11 * kSecond, 0.0), 11 * kSecond);
  EXPECT_TRUE(runner.Done());
  EXPECT_EQ(runner.TakeEnded().size(), 1u);
  EXPECT_TRUE(runner.error().ok());
}

// A console that takes over an arm in the middle of another console's episode waits for it to
// end before starting its own (in lockstep the arm takes no command mid-episode).
TEST(EpisodeRunnerTest, AnEpisodeSomeoneElseStartedRunsToItsEndFirst) {
  EpisodePlan plan;
  plan.episodes = 1;
  EpisodeRunner runner(plan, {"a1"}, 0.1, 10.0);
  v1::ArmsView foreign = View("a1", "theirs", 50, 0);
  foreign.mutable_arms(0)->mutable_telemetry()->set_mode(v1::ARM_MODE_AUTONOMOUS);
  EXPECT_TRUE(runner.OnView(foreign, 0).empty());
  foreign.mutable_arms(0)->mutable_telemetry()->set_mode(v1::ARM_MODE_CORRECTING);
  EXPECT_TRUE(runner.OnView(foreign, kSecond).empty());
  // It ended: the arm holds (its last episode's id may still show).
  foreign.mutable_arms(0)->mutable_telemetry()->set_mode(v1::ARM_MODE_HOLD);
  const auto commands = runner.OnView(foreign, 2 * kSecond);
  ASSERT_EQ(commands.size(), 1u);
  EXPECT_EQ(commands[0].episode().command(), v1::EpisodeCommand::COMMAND_START);
}

TEST(EpisodeRunnerTest, RetriesAFailedStartThenGivesUp) {
  EpisodePlan plan;
  plan.episodes = 1;
  EpisodeRunner runner(plan, {"a1"}, 0.1, 1.0);
  int64_t now = 0;
  for (int attempt = 0; attempt < 5; ++attempt) {
    auto commands = runner.OnView(View("a1", "", 0, now), now);
    ASSERT_EQ(commands.size(), 1u) << attempt;
    runner.CommandResult("a1", absl::UnavailableError("arm not connected"), now);
    EXPECT_TRUE(runner.OnView(View("a1", "", 0, now), now + kSecond / 2).empty());
    now += 2 * kSecond;
  }
  EXPECT_TRUE(runner.Done());
  EXPECT_EQ(runner.error().code(), absl::StatusCode::kUnavailable);
}

TEST(EpisodeRunnerTest, AnIgnoredStartIsSentAgain) {
  EpisodePlan plan;
  EpisodeRunner runner(plan, {"a1"}, 0.1, 1.0);
  ASSERT_EQ(runner.OnView(View("a1", "old", 5, 0), 0).size(), 1u);
  runner.CommandResult("a1", absl::OkStatus(), 0);
  EXPECT_TRUE(runner.OnView(View("a1", "old", 6, 0), 5 * kSecond).empty());
  EXPECT_TRUE(runner.OnView(View("a1", "old", 7, 0), 11 * kSecond).empty());
  EXPECT_EQ(runner.OnView(View("a1", "old", 8, 0), 12 * kSecond).size(), 1u);
}

}  // namespace
}  // namespace drc::console
