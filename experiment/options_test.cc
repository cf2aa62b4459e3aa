// ExperimentOptions: the per-task correction default and what Validate accepts.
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

}  // namespace
}  // namespace drc::experiment
