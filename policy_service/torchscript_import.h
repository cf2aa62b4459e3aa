#ifndef DRC_POLICY_SERVICE_TORCHSCRIPT_IMPORT_H_
#define DRC_POLICY_SERVICE_TORCHSCRIPT_IMPORT_H_

// Wrapping a TorchScript module trained outside drc (examples/python/) into a policy artifact
// that arms run like drc's own: the module gets drc's observation frames normalised with the
// spec's min-max statistics and returns the normalised action chunk (docs/export.md).
//
// The import spec is JSON:
//   {"task": "harvest",                  optional when the caller names the task
//    "image_feature_count": 20, "prediction_horizon": 16,
//    "history": 2, "history_lag": 8,     frames per observation and the step gap between them
//    "normalization": {"observation_min": [F + 7], "observation_max": [F + 7],
//                      "action_min": [7], "action_max": [7]},
//    "epochs": 100, "loss_curve": [...], "seed": 1}   optional, kept in the metadata

#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace drc::policy {

// The artifact bytes (version unset: the server names it on import). `task` overrides the
// spec's. INVALID_ARGUMENT for a malformed spec (naming the field) or bytes that are not
// TorchScript; FAILED_PRECONDITION when the module's input or output does not fit the spec.
// The module is loaded and run once here, exactly as an arm will.
absl::StatusOr<std::string> WrapTorchScript(std::string_view module_bytes,
                                            std::string_view spec_json, const std::string& task);

}  // namespace drc::policy

#endif  // DRC_POLICY_SERVICE_TORCHSCRIPT_IMPORT_H_
