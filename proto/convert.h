#ifndef DRC_PROTO_CONVERT_H_
#define DRC_PROTO_CONVERT_H_

// Conversions between core's value types and their drc.v1 wire messages. Components convert
// here, at their gRPC adapters, and nowhere else.

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/arm_controller.h"
#include "core/correction.h"
#include "core/mode_machine.h"
#include "core/pose.h"
#include "core/safety_limiter.h"
#include "drc/v1/arm_link.pb.h"
#include "drc/v1/common.pb.h"
#include "drc/v1/training.pb.h"

namespace drc::convert {

void ToProto(const core::Pose& pose, drc::v1::Pose* out);
void ToProto(const core::Offset& offset, drc::v1::Offset6* out);
void ToProto(const core::GripperAction& action, drc::v1::GripperAction* out);
void ToProto(const core::SafetyReport& report, drc::v1::SafetyReport* out);

// Wire poses may carry any quaternion; the result is normalised (identity when the quaternion is
// zero or not finite — callers that must refuse such input check IsFinite on the message first).
core::Pose FromProto(const drc::v1::Pose& pose);
core::Offset FromProto(const drc::v1::Offset6& offset);
core::GripperAction FromProto(const drc::v1::GripperAction& action);

drc::v1::ArmMode ToProto(core::ArmMode mode);
drc::v1::CorrectionMethod ToProto(core::CorrectionMethod method);
// nullopt for CORRECTION_METHOD_UNSPECIFIED (and unknown values).
std::optional<core::CorrectionMethod> FromProto(drc::v1::CorrectionMethod method);

// The operator sample core understands, from what the server relayed.
core::OperatorSample FromProto(const drc::v1::OperatorInput& input);

// The named correction selections drc-console train --corrections and drc-experiment
// --corrections offer (docs/policy.md, "Which corrections teach"):
//   interventions  the DRC episodes' held and decaying steps (the default)
//   whole          every step of every DRC episode
//   successful     whole DRC episodes whose outcome is a full success
//   all-successful whole corrected episodes of either method whose outcome is a full success
//   successful-interventions  the held, decaying and takeover steps of those episodes
//   absolute       the absolute episodes' takeover steps
//   drc+absolute   the held, decaying and takeover steps of both
// INVALID_ARGUMENT naming the choices for any other name.
absl::StatusOr<drc::v1::CorrectionSelection> CorrectionSelectionNamed(const std::string& name);
const std::vector<std::string>& CorrectionSelectionNames();
// The names as a person reads them in a flag's help: "interventions, whole, ... or drc+absolute".
std::string CorrectionSelectionChoices();

// drc-experiment --corrections and drc-server --retrain-corrections: each task's own mode.
inline constexpr char kPerTaskCorrections[] = "per-task";
// The correction mode that `mode` means for `task`: `mode` itself, or for kPerTaskCorrections the
// task's own, the ones measured to teach from 5 demonstrations in the gripper frame
// (docs/results/issue11, fifteenth to seventeenth passes): "absolute" for wipe (26/30 at round 3
// against all-successful's 22/30 on the same scenes), "all-successful" for harvest (50/60
// against absolute's 44/60) and for any other task, the mode measured to lose nothing at the
// default start.
std::string CorrectionModeFor(const std::string& mode, const std::string& task);

// The batch mixings drc-console train --mixing and drc-experiment --mixing offer: "equal" (half
// of each batch from D_P, half from D_H: the paper's) and "proportional" (every sample equally
// likely). INVALID_ARGUMENT for any other name.
absl::StatusOr<drc::v1::TrainingConfig::Mixing> MixingNamed(const std::string& name);

// Whether every double in the message is finite.
bool IsFinite(const drc::v1::Pose& pose);
bool IsFinite(const drc::v1::Offset6& offset);

}  // namespace drc::convert

#endif  // DRC_PROTO_CONVERT_H_
