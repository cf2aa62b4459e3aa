#include "server/attention.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace drc::server {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;

AttentionInputs Running() {
  AttentionInputs in;
  in.connected = true;
  in.episode_running = true;
  return in;
}

TEST(AttentionTest, AnArmGoingWellNeedsNothing) {
  Attention a = ScoreAttention(Running());
  EXPECT_DOUBLE_EQ(a.score, 0);
  EXPECT_TRUE(a.reasons.empty());
}

TEST(AttentionTest, FailingGroundTruthOutranksCorrecting) {
  AttentionInputs in = Running();
  in.correcting = true;
  in.has_ground_truth = true;
  in.failing = true;
  in.phase = "grasp";
  Attention a = ScoreAttention(in);
  EXPECT_DOUBLE_EQ(a.score, 0.9);
  EXPECT_THAT(a.reasons, Contains(HasSubstr("failing in grasp")));
  EXPECT_THAT(a.reasons, Contains("correcting"));
}

TEST(AttentionTest, StuckRisesWithTime) {
  AttentionInputs in = Running();
  in.stalled_s = 1.0;
  EXPECT_DOUBLE_EQ(ScoreAttention(in).score, 0);
  in.stalled_s = 2.0;
  EXPECT_DOUBLE_EQ(ScoreAttention(in).score, 0.5);
  in.stalled_s = 6.0;
  EXPECT_NEAR(ScoreAttention(in).score, 0.7, 1e-12);
  in.stalled_s = 60.0;
  EXPECT_DOUBLE_EQ(ScoreAttention(in).score, 0.9);
  in.hold = true;  // a held arm is still on purpose
  EXPECT_DOUBLE_EQ(ScoreAttention(in).score, 0);
}

TEST(AttentionTest, TaskErrorAndEstop) {
  AttentionInputs in = Running();
  in.has_ground_truth = true;
  in.task_error_m = 0.014;
  in.phase = "grasp";
  Attention a = ScoreAttention(in);
  EXPECT_NEAR(a.score, 0.48, 1e-12);
  EXPECT_THAT(a.reasons, Contains("sim: grasp error 14 mm"));
  in.estop = true;
  EXPECT_DOUBLE_EQ(ScoreAttention(in).score, 1.0);
  in.connected = false;
  EXPECT_DOUBLE_EQ(ScoreAttention(in).score, 0.3);
}

}  // namespace
}  // namespace drc::server
