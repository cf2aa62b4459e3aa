#ifndef DRC_SERVER_AUTO_RETRAINING_H_
#define DRC_SERVER_AUTO_RETRAINING_H_

// What the server's automatic trigger trains (drc-server --retrain-*): drc-experiment's main
// protocol, the one measured to make the policy better (docs/results/issue11; README "Results
// now"), so that a fleet retraining on its own runs what the experiment measured. One struct,
// held by ServerOptions and TrainingOptions alike.

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "proto/convert.h"

namespace drc::server {

struct AutoRetraining {
  // The corrections: a convert::CorrectionSelectionNamed mode, or kPerTaskCorrections for each
  // task's own (convert::CorrectionModeFor).
  std::string corrections = convert::kPerTaskCorrections;
  // CorrectionSelection.exclude_before_press_steps: the policy's own steps among this many
  // before each press are left out (drc-experiment --exclude-before-press-steps). At most 1000.
  uint32_t exclude_before_press_steps = 0;
  // CorrectionSelection.relabel_before_press_steps: the policy's own steps among this many before
  // each press take the press's correction (drc-experiment --relabel-before-press-steps). At most
  // 1000, and not with exclude_before_press_steps.
  uint32_t relabel_before_press_steps = 0;
  // TrainingConfig.action_frame of a job with no parent yet (from scratch); a warm start keeps
  // its parent's frame.
  std::string action_frame = "gripper";
  // TrainingConfig.epochs; 0 = the trainer's (500 warm-started, 1500 from scratch: the
  // experiment's --update-epochs and --pretrain-epochs).
  uint32_t epochs = 0;
  // The parent: "pretrained" warm-starts every update from the task's newest policy drc trained
  // from scratch (its latest pretraining), on every correction so far (drc-experiment
  // --retrain-from pretrained; chained updates solved 30/60 harvest scenes at round 3 against
  // its 38/60, McNemar p = 0.15, docs/policy.md); "newest" from the newest policy drc trained.
  std::string from = "pretrained";

  // INVALID_ARGUMENT naming the first bad --retrain-* value.
  absl::Status Validate() const;
};

// The limits on CorrectionSelection's two choices for the policy's own steps before a press, in
// the one place both the server's API (TrainingConfig, naming the fields) and its start-up
// (--retrain-*, naming the flags) apply them: each at most 1000 steps, and not both, since a
// step before a press is either left out or relabelled. INVALID_ARGUMENT naming the value.
absl::Status ValidateBeforePressChoice(uint32_t exclude_steps, absl::string_view exclude_name,
                                       uint32_t relabel_steps, absl::string_view relabel_name);

}  // namespace drc::server

#endif  // DRC_SERVER_AUTO_RETRAINING_H_
