#include "server/auto_retraining.h"

#include <utility>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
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
  DRC_RETURN_IF_ERROR(ValidateBeforePressChoice(
      exclude_before_press_steps, "--retrain-exclude-before-press-steps",
      relabel_before_press_steps, "--retrain-relabel-before-press-steps"));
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

absl::Status ValidateBeforePressChoice(uint32_t exclude_steps, absl::string_view exclude_name,
                                       uint32_t relabel_steps, absl::string_view relabel_name) {
  constexpr uint32_t kMaxSteps = 1000;
  for (const auto& [steps, name] :
       {std::pair{exclude_steps, exclude_name}, std::pair{relabel_steps, relabel_name}}) {
    if (steps > kMaxSteps) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, " must be at most ", kMaxSteps, ", not ", steps));
    }
  }
  if (exclude_steps > 0 && relabel_steps > 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(exclude_name, " and ", relabel_name,
                     " are both set: a step before a press is either left out or relabelled"));
  }
  return absl::OkStatus();
}

}  // namespace drc::server
