#ifndef DRC_OPERATOR_CONSOLE_NAMES_H_
#define DRC_OPERATOR_CONSOLE_NAMES_H_

// The words the console uses for the wire enums, on the command line and in its output
// ("drc", "corrected", "autonomous", "running"), both ways. Pure functions.

#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "drc/v1/common.pb.h"
#include "drc/v1/episodes.pb.h"
#include "drc/v1/training.pb.h"

namespace drc::console {

// "drc", "absolute", "teleop"; "-" for UNSPECIFIED.
std::string MethodName(v1::CorrectionMethod method);
// Accepts the names above (any case); INVALID_ARGUMENT otherwise.
absl::StatusOr<v1::CorrectionMethod> ParseMethod(std::string_view name);

// "demo", "corrected", "evaluation"; "-" for UNSPECIFIED.
std::string TagName(v1::DatasetTag tag);
absl::StatusOr<v1::DatasetTag> ParseTag(std::string_view name);

// "autonomous", "correcting", "teleop", "hold", "estop"; "-" for UNSPECIFIED.
std::string ModeName(v1::ArmMode mode);

// "autonomous", "held", "decaying", "takeover"; "-" for UNSPECIFIED.
std::string SegmentName(v1::StepSegment segment);

// "queued", "running", "succeeded", "failed", "cancelled"; "-" for UNSPECIFIED.
std::string JobStateName(v1::JobState state);
absl::StatusOr<v1::JobState> ParseJobState(std::string_view name);

}  // namespace drc::console

#endif  // DRC_OPERATOR_CONSOLE_NAMES_H_
