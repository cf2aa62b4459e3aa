// ExperimentOptions: the per-task correction default, what Validate accepts and --quick.
#include <gtest/gtest.h>

#include <string>

#include "experiment/protocol.h"

namespace drc::experiment {
namespace {

TEST(ExperimentOptionsTest, TheDefaultNamesEachTasksOwnCorrectionMode) {
  const ExperimentOptions options;
  EXPECT_EQ(options.corrections, kPerTaskCorrections);
  EXPECT_EQ(options.CorrectionsFor("harvest"), "all-successful");
  EXPECT_EQ(options.CorrectionsFor("wipe"), "absolute");
}

TEST(ExperimentOptionsTest, ANamedModeAppliesToEveryTask) {
  ExperimentOptions options;
  options.corrections = "whole";
  EXPECT_EQ(options.CorrectionsFor("harvest"), "whole");
  EXPECT_EQ(options.CorrectionsFor("wipe"), "whole");
}

TEST(ExperimentOptionsTest, ValidateAcceptsPerTaskAndTheNamedModesOnly) {
  ExperimentOptions options;
  EXPECT_TRUE(options.Validate().ok());
  for (const char* name : {"all-successful", "absolute", "interventions", "drc+absolute"}) {
    options.corrections = name;
    EXPECT_TRUE(options.Validate().ok()) << name;
  }
  options.corrections = "per-tusk";
  const absl::Status status = options.Validate();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(status.message()).find("per-tusk"), std::string::npos) << status;
  EXPECT_NE(std::string(status.message()).find(kPerTaskCorrections), std::string::npos) << status;
}

TEST(ExperimentOptionsTest, QuickShrinksTheProtocolButKeepsWhatTheUserSet) {
  ExperimentOptions shrunk;
  shrunk.ApplyQuick();
  EXPECT_EQ(shrunk.demos, 3);
  EXPECT_EQ(shrunk.rounds, 1);
  EXPECT_EQ(shrunk.corrections_per_round, 3);
  EXPECT_EQ(shrunk.pretrain_epochs, 20);
  EXPECT_DOUBLE_EQ(shrunk.episode_time_limit_s, 30.0);

  ExperimentOptions kept;
  kept.corrections_per_round = 5;
  kept.rounds = 2;
  kept.ApplyQuick([](const std::string& flag) {
    return flag == "--corrections-per-round" || flag == "--rounds";
  });
  EXPECT_EQ(kept.corrections_per_round, 5);
  EXPECT_EQ(kept.rounds, 2);
  EXPECT_EQ(kept.demos, 3);
  EXPECT_EQ(kept.update_epochs, 10);
}

TEST(ExperimentOptionsTest, ExpertFlagsMustBeNameEqualsValue) {
  ExperimentOptions options;
  options.expert_flags = {"handle-range-m=0.15", "settle-s=0.4"};
  EXPECT_TRUE(options.Validate().ok());
  for (const char* bad : {"handle-range-m", "=0.15", "handle-range-m=", "Handle=1", "a b=1"}) {
    options.expert_flags = {bad};
    const absl::Status status = options.Validate();
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(status.message().find(std::string("'") + bad + "'"), std::string::npos)
        << status.message();
  }
}

}  // namespace
}  // namespace drc::experiment
