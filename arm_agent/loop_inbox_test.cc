#include "arm_agent/loop_inbox.h"

#include <gtest/gtest.h>

#include <atomic>
#include <optional>

namespace drc::arm {
namespace {

TEST(LoopInboxTest, PushesArriveInOrderAndWakeALockstepWait) {
  LoopInbox inbox(/*lockstep=*/true);
  const std::atomic<bool> stop{false};
  uint64_t seen = 0;
  drc::v1::OperatorInput input;
  input.set_answers_step(3);
  inbox.PushInput(input);
  inbox.PushCommand(LoopCommand{LoopCommand::Kind::kLinkDown, {}, {}, {}});
  // Both arrivals were counted, so the wait returns at once (the timeout would take an hour).
  inbox.WaitForArrival(&seen, 3'600'000'000'000, stop);
  EXPECT_EQ(seen, 2u);
  std::optional<drc::v1::OperatorInput> popped = inbox.PopInput();
  ASSERT_TRUE(popped);
  EXPECT_EQ(popped->answers_step(), 3u);
  EXPECT_FALSE(inbox.PopInput());
  std::optional<LoopCommand> command = inbox.PopCommand();
  ASSERT_TRUE(command);
  EXPECT_EQ(command->kind, LoopCommand::Kind::kLinkDown);
}

TEST(LoopInboxTest, AFullInputMailboxDropsAndCounts) {
  LoopInbox inbox(/*lockstep=*/false);
  for (int i = 0; i < 300; ++i) inbox.PushInput(drc::v1::OperatorInput());
  EXPECT_EQ(inbox.dropped_inputs(), 300u - 256u);
}

}  // namespace
}  // namespace drc::arm
