#include "server/outgoing_queue.h"

#include <gtest/gtest.h>

#include <string>

#include "common/allocation_counter.h"
#include "google/protobuf/util/message_differencer.h"
#include "proto/fill_every_field.h"

namespace drc::server {
namespace {

using google::protobuf::util::MessageDifferencer;

v1::ServerToArm Ping(uint64_t nonce) {
  v1::ServerToArm message;
  message.mutable_ping()->set_nonce(nonce);
  return message;
}

v1::OperatorInput Input(double dx) {
  v1::OperatorInput input;
  input.set_arm_id("arm-1");
  input.set_pedal(true);
  input.mutable_handle_displacement()->set_dx_m(dx);
  input.set_operator_id("desk-1 (operator)");
  return input;
}

TEST(OutgoingQueueTest, UrgentGoBeforeBulkAndEachKindInTheOrderQueued) {
  OutgoingQueue queue;
  queue.Push(Ping(1), true);
  queue.PushInput(Input(0.001), 7, 100);
  queue.Push(Ping(2), true);
  queue.Push(Ping(3), false);
  ASSERT_EQ(queue.size(), 4u);
  v1::ServerToArm out;
  int64_t stamp = -1;
  ASSERT_TRUE(queue.Take(out, stamp));
  EXPECT_EQ(out.input().input_seq(), 7u);
  EXPECT_DOUBLE_EQ(out.input().handle_displacement().dx_m(), 0.001);
  EXPECT_EQ(out.input().operator_id(), "desk-1 (operator)");
  EXPECT_EQ(stamp, 100);
  ASSERT_TRUE(queue.Take(out, stamp));
  EXPECT_EQ(out.ping().nonce(), 3u);
  EXPECT_EQ(stamp, 0);
  ASSERT_TRUE(queue.Take(out, stamp));
  EXPECT_EQ(out.ping().nonce(), 1u);
  ASSERT_TRUE(queue.Take(out, stamp));
  EXPECT_EQ(out.ping().nonce(), 2u);
  EXPECT_FALSE(queue.Take(out, stamp));
  EXPECT_EQ(queue.size(), 0u);
}

TEST(OutgoingQueueTest, KeepsTheOrderAcrossTheRingsGrowthAndWrap) {
  OutgoingQueue queue;
  v1::ServerToArm out;
  int64_t stamp = 0;
  uint64_t queued = 0, taken = 0;
  for (int round = 0; round < 5; ++round) {
    for (int i = 0; i < 13; ++i) queue.Push(Ping(++queued), false);
    for (int i = 0; i < 9; ++i) {
      ASSERT_TRUE(queue.Take(out, stamp));
      EXPECT_EQ(out.ping().nonce(), ++taken);
    }
  }
  while (queue.Take(out, stamp)) EXPECT_EQ(out.ping().nonce(), ++taken);
  EXPECT_EQ(taken, queued);
}

TEST(OutgoingQueueTest, ClearDropsEveryQueuedMessage) {
  OutgoingQueue queue;
  queue.Push(Ping(1), true);
  queue.PushInput(Input(0.0), 1, 1);
  queue.Clear();
  EXPECT_EQ(queue.size(), 0u);
  v1::ServerToArm out;
  int64_t stamp = 0;
  EXPECT_FALSE(queue.Take(out, stamp));
}

TEST(OutgoingQueueTest, TheReusingCopyCopiesEveryFieldOfAnInput) {
  v1::OperatorInput from, to;
  int next = 1;
  testing::FillEveryField(&from, &next);
  testing::FillEveryField(&to, &next);
  CopyInputReusing(from, &to);
  EXPECT_TRUE(MessageDifferencer::Equals(from, to)) << to.DebugString();
  // And every field back to its default.
  const v1::OperatorInput empty;
  CopyInputReusing(empty, &to);
  EXPECT_TRUE(MessageDifferencer::Equals(empty, to)) << to.DebugString();
}

TEST(OutgoingQueueTest, ForwardingAnInputAllocatesNothingOnceAFewHaveBeenWritten) {
  OutgoingQueue queue;
  v1::ServerToArm in_flight;  // as the stream's message being written
  int64_t stamp = 0;
  uint64_t sequence = 0;
  const v1::OperatorInput input = Input(0.002);
  auto forward = [&] {
    queue.PushInput(input, ++sequence, 5);
    ASSERT_TRUE(queue.Take(in_flight, stamp));
  };
  for (int i = 0; i < 4; ++i) forward();
  {
    common::ScopedAllocationCounter allocations;
    for (int i = 0; i < 1000; ++i) forward();
    EXPECT_EQ(allocations.count(), 0);
  }
  EXPECT_EQ(in_flight.input().input_seq(), sequence);
  // Other messages between inputs (here a ping written in between) leave the spare inputs be.
  queue.Push(Ping(1), true);
  ASSERT_TRUE(queue.Take(in_flight, stamp));
  common::ScopedAllocationCounter allocations;
  for (int i = 0; i < 10; ++i) forward();
  EXPECT_EQ(allocations.count(), 0);
}

}  // namespace
}  // namespace drc::server
