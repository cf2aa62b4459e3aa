#include "core/mode_machine.h"

#include <gtest/gtest.h>

#include <vector>

namespace drc::core {
namespace {

const std::vector<ArmMode> kModes = {ArmMode::kAutonomous, ArmMode::kCorrecting, ArmMode::kTeleop,
                                     ArmMode::kHold, ArmMode::kEStop};
const std::vector<ModeEvent> kEvents = {
    ModeEvent::kPedalDown, ModeEvent::kPedalUp, ModeEvent::kEnterTeleop, ModeEvent::kLeaveTeleop,
    ModeEvent::kHold,      ModeEvent::kResume,  ModeEvent::kEStop,       ModeEvent::kResetEStop};

struct Expected {
  ArmMode from;
  ModeEvent event;
  bool legal;
  ArmMode to;
};

// The full transition table: every (mode, event) pair is listed.
const std::vector<Expected> kTable = {
    {ArmMode::kAutonomous, ModeEvent::kPedalDown, true, ArmMode::kCorrecting},
    {ArmMode::kAutonomous, ModeEvent::kPedalUp, true, ArmMode::kAutonomous},
    {ArmMode::kAutonomous, ModeEvent::kEnterTeleop, true, ArmMode::kTeleop},
    {ArmMode::kAutonomous, ModeEvent::kLeaveTeleop, false, ArmMode::kAutonomous},
    {ArmMode::kAutonomous, ModeEvent::kHold, true, ArmMode::kHold},
    {ArmMode::kAutonomous, ModeEvent::kResume, true, ArmMode::kAutonomous},
    {ArmMode::kAutonomous, ModeEvent::kEStop, true, ArmMode::kEStop},
    {ArmMode::kAutonomous, ModeEvent::kResetEStop, false, ArmMode::kAutonomous},
    {ArmMode::kCorrecting, ModeEvent::kPedalDown, true, ArmMode::kCorrecting},
    {ArmMode::kCorrecting, ModeEvent::kPedalUp, true, ArmMode::kAutonomous},
    {ArmMode::kCorrecting, ModeEvent::kEnterTeleop, true, ArmMode::kTeleop},
    {ArmMode::kCorrecting, ModeEvent::kLeaveTeleop, false, ArmMode::kCorrecting},
    {ArmMode::kCorrecting, ModeEvent::kHold, true, ArmMode::kHold},
    {ArmMode::kCorrecting, ModeEvent::kResume, false, ArmMode::kCorrecting},
    {ArmMode::kCorrecting, ModeEvent::kEStop, true, ArmMode::kEStop},
    {ArmMode::kCorrecting, ModeEvent::kResetEStop, false, ArmMode::kCorrecting},
    {ArmMode::kTeleop, ModeEvent::kPedalDown, true, ArmMode::kTeleop},
    {ArmMode::kTeleop, ModeEvent::kPedalUp, true, ArmMode::kTeleop},
    {ArmMode::kTeleop, ModeEvent::kEnterTeleop, true, ArmMode::kTeleop},
    {ArmMode::kTeleop, ModeEvent::kLeaveTeleop, true, ArmMode::kAutonomous},
    {ArmMode::kTeleop, ModeEvent::kHold, true, ArmMode::kHold},
    {ArmMode::kTeleop, ModeEvent::kResume, true, ArmMode::kAutonomous},
    {ArmMode::kTeleop, ModeEvent::kEStop, true, ArmMode::kEStop},
    {ArmMode::kTeleop, ModeEvent::kResetEStop, false, ArmMode::kTeleop},
    {ArmMode::kHold, ModeEvent::kPedalDown, true, ArmMode::kHold},
    {ArmMode::kHold, ModeEvent::kPedalUp, true, ArmMode::kHold},
    {ArmMode::kHold, ModeEvent::kEnterTeleop, true, ArmMode::kTeleop},
    {ArmMode::kHold, ModeEvent::kLeaveTeleop, false, ArmMode::kHold},
    {ArmMode::kHold, ModeEvent::kHold, true, ArmMode::kHold},
    {ArmMode::kHold, ModeEvent::kResume, true, ArmMode::kAutonomous},
    {ArmMode::kHold, ModeEvent::kEStop, true, ArmMode::kEStop},
    {ArmMode::kHold, ModeEvent::kResetEStop, false, ArmMode::kHold},
    {ArmMode::kEStop, ModeEvent::kPedalDown, true, ArmMode::kEStop},
    {ArmMode::kEStop, ModeEvent::kPedalUp, true, ArmMode::kEStop},
    {ArmMode::kEStop, ModeEvent::kEnterTeleop, false, ArmMode::kEStop},
    {ArmMode::kEStop, ModeEvent::kLeaveTeleop, false, ArmMode::kEStop},
    {ArmMode::kEStop, ModeEvent::kHold, false, ArmMode::kEStop},
    {ArmMode::kEStop, ModeEvent::kResume, false, ArmMode::kEStop},
    {ArmMode::kEStop, ModeEvent::kEStop, true, ArmMode::kEStop},
    {ArmMode::kEStop, ModeEvent::kResetEStop, true, ArmMode::kHold},
};

TEST(ModeMachineTest, TableCoversEveryPair) {
  EXPECT_EQ(kTable.size(), kModes.size() * kEvents.size());
}

TEST(ModeMachineTest, EveryTransitionMatchesTheTable) {
  for (const Expected& row : kTable) {
    ModeMachine machine(row.from);
    const absl::Status status = machine.Apply(row.event);
    EXPECT_EQ(status.ok(), row.legal)
        << ArmModeName(row.from) << " + " << ModeEventName(row.event) << ": " << status;
    EXPECT_EQ(machine.mode(), row.to) << ArmModeName(row.from) << " + " << ModeEventName(row.event);
    if (!row.legal) {
      EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition);
    }
  }
}

TEST(ModeMachineTest, EStopIsLatchedUntilReset) {
  ModeMachine machine(ArmMode::kAutonomous);
  ASSERT_TRUE(machine.Apply(ModeEvent::kEStop).ok());
  EXPECT_FALSE(machine.Apply(ModeEvent::kResume).ok());
  EXPECT_EQ(machine.mode(), ArmMode::kEStop);
  ASSERT_TRUE(machine.Apply(ModeEvent::kResetEStop).ok());
  EXPECT_EQ(machine.mode(), ArmMode::kHold);  // never straight back to moving
}

TEST(ModeMachineTest, IllegalTransitionMessageNamesEventAndMode) {
  ModeMachine machine(ArmMode::kEStop);
  const absl::Status status = machine.Apply(ModeEvent::kResume);
  EXPECT_NE(status.message().find("resume"), std::string::npos);
  EXPECT_NE(status.message().find("estop"), std::string::npos);
}

}  // namespace
}  // namespace drc::core
