// Checks that the generated API is usable as the components use it: messages round-trip through
// the wire format and every service has its generated stub.
#include <gtest/gtest.h>

#include "drc/v1/arm_link.grpc.pb.h"
#include "drc/v1/episodes.grpc.pb.h"
#include "drc/v1/operator.grpc.pb.h"
#include "drc/v1/policies.grpc.pb.h"
#include "drc/v1/trainer.grpc.pb.h"
#include "drc/v1/training.grpc.pb.h"

namespace drc::v1 {
namespace {

TEST(ProtoTest, StepRecordRoundTripsThroughTheWire) {
  StepRecord step;
  step.set_episode_id("arm-1-00ab-3");
  step.set_step_index(42);
  step.mutable_offset()->set_dx_m(0.012);
  step.mutable_executed_action()->mutable_pose()->set_qw(1.0);
  step.set_pedal_held(true);
  step.set_method(CORRECTION_METHOD_DRC);

  std::string wire;
  ASSERT_TRUE(step.SerializeToString(&wire));
  StepRecord back;
  ASSERT_TRUE(back.ParseFromString(wire));
  EXPECT_EQ(back.episode_id(), "arm-1-00ab-3");
  EXPECT_EQ(back.step_index(), 42u);
  EXPECT_DOUBLE_EQ(back.offset().dx_m(), 0.012);
  EXPECT_TRUE(back.pedal_held());
  EXPECT_EQ(back.method(), CORRECTION_METHOD_DRC);
}

TEST(ProtoTest, EveryServiceHasAStub) {
  EXPECT_STREQ(ArmLink::service_full_name(), "drc.v1.ArmLink");
  EXPECT_STREQ(Operator::service_full_name(), "drc.v1.Operator");
  EXPECT_STREQ(Episodes::service_full_name(), "drc.v1.Episodes");
  EXPECT_STREQ(Training::service_full_name(), "drc.v1.Training");
  EXPECT_STREQ(Policies::service_full_name(), "drc.v1.Policies");
  EXPECT_STREQ(Trainer::service_full_name(), "drc.v1.Trainer");
}

TEST(ProtoTest, OptionalRoundDistinguishesUnsetFromZero) {
  EpisodeFilter filter;
  EXPECT_FALSE(filter.has_round());
  filter.set_round(0);
  EXPECT_TRUE(filter.has_round());
}

}  // namespace
}  // namespace drc::v1
