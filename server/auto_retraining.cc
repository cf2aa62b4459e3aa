#include "server/auto_retraining.h"

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "policy_service/artifact.h"

namespace drc::server {

absl::Status AutoRetraining::Validate() const {
  if (corrections != convert::kPerTaskCorrections) {
    absl::StatusOr<v1::CorrectionSelection> named = convert::CorrectionSelectionNamed(corrections);
    if (!named.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("--retrain-corrections: ", named.status().message(), ", or ",
                       convert::kPerTaskCorrections));
    }
  }
  if (exclude_before_press_steps > 1000) {
    return absl::InvalidArgumentError(
        absl::StrCat("--retrain-exclude-before-press-steps must be at most 1000, not ",
                     exclude_before_press_steps));
  }
  if (relabel_before_press_steps > 1000) {
    return absl::InvalidArgumentError(
        absl::StrCat("--retrain-relabel-before-press-steps must be at most 1000, not ",
                     relabel_before_press_steps));
  }
  if (exclude_before_press_steps > 0 && relabel_before_press_steps > 0) {
    return absl::InvalidArgumentError(
        "--retrain-exclude-before-press-steps and --retrain-relabel-before-press-steps are both "
        "set: a step before a press is either left out or relabelled");
  }
  if (!policy::IsActionFrame(action_frame)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--retrain-action-frame must be base or gripper, not '", action_frame, "'"));
  }
  if (from != "pretrained" && from != "newest") {
    return absl::InvalidArgumentError(
        absl::StrCat("--retrain-from must be pretrained or newest, not '", from, "'"));
  }
  return absl::OkStatus();
}

}  // namespace drc::server
