#include "operator_console/input_encoder.h"

#include <gtest/gtest.h>

namespace drc::console {
namespace {

constexpr int64_t kMs = 1'000'000;

HandleState Held(double dx) {
  HandleState handle;
  handle.pedal = true;
  handle.displacement.translation_m.x() = dx;
  return handle;
}

TEST(InputEncoderTest, HeldPedalGoesOutEveryTickWithIncreasingSequence) {
  InputEncoder encoder;
  SendParams params;
  params.method = v1::CORRECTION_METHOD_DRC;
  params.decay_rate = 0.07;
  uint64_t last_seq = 0;
  for (int i = 0; i < 5; ++i) {
    auto out = encoder.Encode("a1", Held(0.001 * i), params, i * 20 * kMs, true);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].arm_id(), "a1");
    EXPECT_TRUE(out[0].pedal());
    EXPECT_GT(out[0].input_seq(), last_seq);
    last_seq = out[0].input_seq();
    EXPECT_EQ(out[0].stamp_ns(), i * 20 * kMs);
    EXPECT_DOUBLE_EQ(out[0].handle_displacement().dx_m(), 0.001 * i);
    EXPECT_EQ(out[0].method(), v1::CORRECTION_METHOD_DRC);
    EXPECT_EQ(out[0].decay_rate(), 0.07);
  }
}

TEST(InputEncoderTest, TheHandlesMethodWinsOverTheSessions) {
  InputEncoder encoder;
  SendParams params;
  params.method = v1::CORRECTION_METHOD_DRC;
  HandleState escalated = Held(0.01);
  escalated.method = v1::CORRECTION_METHOD_ABSOLUTE;
  auto out = encoder.Encode("a1", escalated, params, 0, true);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].method(), v1::CORRECTION_METHOD_ABSOLUTE);
  out = encoder.Encode("a1", Held(0.01), params, 20 * kMs, true);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].method(), v1::CORRECTION_METHOD_DRC);
}

TEST(InputEncoderTest, AResentAnswerIsTheSameAnswerUnderTheNextSequenceNumber) {
  InputEncoder encoder;
  const v1::OperatorInput first = encoder.Answer("a1", Held(0.01), {}, 42, 0);
  const v1::OperatorInput again = encoder.Resend(first, 5 * kMs);
  EXPECT_GT(again.input_seq(), first.input_seq());
  EXPECT_EQ(again.answers_step(), 42u);
  EXPECT_TRUE(again.pedal());
  EXPECT_DOUBLE_EQ(again.handle_displacement().dx_m(), 0.01);
  EXPECT_EQ(again.stamp_ns(), 5 * kMs);
  // The numbering goes on from there.
  EXPECT_GT(encoder.Answer("a1", Held(0.0), {}, 43, 6 * kMs).input_seq(), again.input_seq());
}

TEST(InputEncoderTest, DeviceEventsGoOutAtOnceButRateCapped) {
  InputEncoder encoder;
  EXPECT_EQ(encoder.Encode("a1", Held(0.0), {}, 0, false).size(), 1u);
  EXPECT_EQ(encoder.Encode("a1", Held(0.001), {}, 1 * kMs, false).size(), 0u);
  EXPECT_EQ(encoder.Encode("a1", Held(0.002), {}, 3 * kMs, false).size(), 1u);
  // A tick always sends.
  EXPECT_EQ(encoder.Encode("a1", Held(0.002), {}, 3 * kMs + 1, true).size(), 1u);
}

TEST(InputEncoderTest, ReleaseIsRepeatedThenNothingIsSent) {
  InputEncoder encoder;
  encoder.Encode("a1", Held(0.01), {}, 0, true);
  int releases = 0;
  for (int i = 1; i <= 10; ++i) {
    for (const v1::OperatorInput& input :
         encoder.Encode("a1", HandleState(), {}, i * 20 * kMs, true)) {
      EXPECT_FALSE(input.pedal());
      EXPECT_EQ(input.handle_displacement().dx_m(), 0.0);
      ++releases;
    }
  }
  EXPECT_EQ(releases, 3);
}

TEST(InputEncoderTest, SwitchingArmsReleasesTheOldOneFirst) {
  InputEncoder encoder;
  encoder.Encode("a1", Held(0.01), {}, 0, true);
  auto out = encoder.Encode("a2", Held(0.0), {}, 20 * kMs, true);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].arm_id(), "a1");
  EXPECT_FALSE(out[0].pedal());
  EXPECT_EQ(out[1].arm_id(), "a2");
  EXPECT_TRUE(out[1].pedal());
  EXPECT_LT(out[0].input_seq(), out[1].input_seq());
}

TEST(InputEncoderTest, NoArmMeansNothingHeld) {
  InputEncoder encoder;
  EXPECT_TRUE(encoder.Encode("", Held(0.01), {}, 0, true).empty());
}

TEST(InputEncoderTest, GripperOnlyWhenCommanded) {
  InputEncoder encoder;
  HandleState handle = Held(0.0);
  auto out = encoder.Encode("a1", handle, {}, 0, true);
  EXPECT_FALSE(out[0].has_gripper());
  handle.has_gripper = true;
  handle.gripper_opening = 0.0;
  out = encoder.Encode("a1", handle, {}, 20 * kMs, true);
  EXPECT_TRUE(out[0].has_gripper());
  EXPECT_EQ(out[0].gripper_opening(), 0.0);
}

}  // namespace
}  // namespace drc::console
