#include "proto/convert.h"

#include <gtest/gtest.h>

namespace drc::convert {
namespace {

using v1::CorrectionSelection;

TEST(CorrectionSelectionTest, EveryNameStandsForTheSelectionDocsPolicyMdDescribes) {
  const CorrectionSelection interventions = *CorrectionSelectionNamed("interventions");
  EXPECT_EQ(interventions.steps(), CorrectionSelection::STEPS_INTERVENTIONS);
  EXPECT_FALSE(interventions.has_min_outcome_score());
  ASSERT_EQ(interventions.methods_size(), 1);
  EXPECT_EQ(interventions.methods(0), v1::CORRECTION_METHOD_DRC);

  const CorrectionSelection whole = *CorrectionSelectionNamed("whole");
  EXPECT_EQ(whole.steps(), CorrectionSelection::STEPS_WHOLE_EPISODE);
  EXPECT_FALSE(whole.has_min_outcome_score());

  const CorrectionSelection successful = *CorrectionSelectionNamed("successful");
  EXPECT_EQ(successful.steps(), CorrectionSelection::STEPS_WHOLE_EPISODE);
  EXPECT_DOUBLE_EQ(successful.min_outcome_score(), 1.0);

  const CorrectionSelection absolute = *CorrectionSelectionNamed("absolute");
  EXPECT_EQ(absolute.steps(), CorrectionSelection::STEPS_INTERVENTIONS);
  ASSERT_EQ(absolute.methods_size(), 1);
  EXPECT_EQ(absolute.methods(0), v1::CORRECTION_METHOD_ABSOLUTE);

  EXPECT_EQ(CorrectionSelectionNamed("drc+absolute")->methods_size(), 2);

  const CorrectionSelection all_successful = *CorrectionSelectionNamed("all-successful");
  EXPECT_EQ(all_successful.steps(), CorrectionSelection::STEPS_WHOLE_EPISODE);
  EXPECT_DOUBLE_EQ(all_successful.min_outcome_score(), 1.0);
  EXPECT_EQ(all_successful.methods_size(), 2);

  const CorrectionSelection their_interventions =
      *CorrectionSelectionNamed("successful-interventions");
  EXPECT_EQ(their_interventions.steps(), CorrectionSelection::STEPS_INTERVENTIONS);
  EXPECT_EQ(their_interventions.context_steps(), 0u);
  EXPECT_DOUBLE_EQ(their_interventions.min_outcome_score(), 1.0);
  EXPECT_EQ(their_interventions.methods_size(), 2);

  EXPECT_EQ(CorrectionSelectionNames().size(), 7u);
  EXPECT_EQ(CorrectionSelectionChoices(),
            "interventions, whole, successful, all-successful, successful-interventions, absolute "
            "or drc+absolute");
  for (const std::string& name : CorrectionSelectionNames()) {
    EXPECT_TRUE(CorrectionSelectionNamed(name).ok()) << name;
  }
}

TEST(CorrectionSelectionTest, AnUnknownNameIsInvalidAndTheMessageListsTheChoices) {
  const absl::StatusOr<CorrectionSelection> unknown = CorrectionSelectionNamed("everything");
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.status().message().find("drc+absolute"), std::string::npos);
}

TEST(MixingTest, TheTwoNamesAndNothingElse) {
  EXPECT_EQ(*MixingNamed("equal"), v1::TrainingConfig::MIXING_EQUAL);
  EXPECT_EQ(*MixingNamed("proportional"), v1::TrainingConfig::MIXING_PROPORTIONAL);
  const absl::StatusOr<v1::TrainingConfig::Mixing> unknown = MixingNamed("half");
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.status().message().find("equal or proportional"), std::string::npos);
}

// Every field of an operator input the arm acts on reaches its sample.
TEST(OperatorInputTest, ASampleCarriesPedalHandleGripperAndReGrip) {
  v1::OperatorInput input;
  input.set_input_seq(7);
  input.set_pedal(true);
  input.mutable_handle_displacement()->set_dy_m(0.02);
  input.set_has_gripper(true);
  input.set_gripper_opening(0.25);
  input.set_indexing(true);
  input.set_method(v1::CORRECTION_METHOD_ABSOLUTE);
  const core::OperatorSample sample = FromProto(input);
  EXPECT_EQ(sample.input_seq, 7u);
  EXPECT_TRUE(sample.pedal);
  EXPECT_EQ(sample.handle_displacement.translation_m.y(), 0.02);
  EXPECT_TRUE(sample.has_gripper);
  EXPECT_EQ(sample.gripper_opening, 0.25);
  EXPECT_TRUE(sample.indexing);
  ASSERT_TRUE(sample.method.has_value());
  EXPECT_EQ(*sample.method, core::CorrectionMethod::kAbsolute);
  input.set_indexing(false);
  EXPECT_FALSE(FromProto(input).indexing);
}

}  // namespace
}  // namespace drc::convert
