#include "operator_console/names.h"

#include <array>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace drc::console {
namespace {

template <typename Enum, size_t N>
std::string NameOf(const std::array<std::pair<Enum, const char*>, N>& table, Enum value) {
  for (const auto& [entry, name] : table) {
    if (entry == value) return name;
  }
  return "-";
}

template <typename Enum, size_t N>
absl::StatusOr<Enum> Parse(const std::array<std::pair<Enum, const char*>, N>& table,
                           std::string_view name, std::string_view what) {
  const std::string lower = absl::AsciiStrToLower(std::string(name));
  std::vector<std::string> known;
  for (const auto& [entry, entry_name] : table) {
    if (lower == entry_name) return entry;
    known.push_back(entry_name);
  }
  return absl::InvalidArgumentError(absl::StrCat("unknown ", std::string(what), " '",
                                                 std::string(name), "' (one of ",
                                                 absl::StrJoin(known, ", "), ")"));
}

constexpr std::array<std::pair<v1::CorrectionMethod, const char*>, 3> kMethods = {{
    {v1::CORRECTION_METHOD_DRC, "drc"},
    {v1::CORRECTION_METHOD_ABSOLUTE, "absolute"},
    {v1::CORRECTION_METHOD_TELEOP, "teleop"},
}};

constexpr std::array<std::pair<v1::DatasetTag, const char*>, 3> kTags = {{
    {v1::DATASET_TAG_DEMO, "demo"},
    {v1::DATASET_TAG_CORRECTED, "corrected"},
    {v1::DATASET_TAG_EVALUATION, "evaluation"},
}};

constexpr std::array<std::pair<v1::ArmMode, const char*>, 5> kModes = {{
    {v1::ARM_MODE_AUTONOMOUS, "autonomous"},
    {v1::ARM_MODE_CORRECTING, "correcting"},
    {v1::ARM_MODE_TELEOP, "teleop"},
    {v1::ARM_MODE_HOLD, "hold"},
    {v1::ARM_MODE_ESTOP, "estop"},
}};

constexpr std::array<std::pair<v1::StepSegment, const char*>, 4> kSegments = {{
    {v1::STEP_SEGMENT_AUTONOMOUS, "autonomous"},
    {v1::STEP_SEGMENT_HELD, "held"},
    {v1::STEP_SEGMENT_DECAYING, "decaying"},
    {v1::STEP_SEGMENT_TAKEOVER, "takeover"},
}};

constexpr std::array<std::pair<v1::JobState, const char*>, 5> kJobStates = {{
    {v1::JOB_STATE_QUEUED, "queued"},
    {v1::JOB_STATE_RUNNING, "running"},
    {v1::JOB_STATE_SUCCEEDED, "succeeded"},
    {v1::JOB_STATE_FAILED, "failed"},
    {v1::JOB_STATE_CANCELLED, "cancelled"},
}};

}  // namespace

std::string MethodName(v1::CorrectionMethod method) { return NameOf(kMethods, method); }
absl::StatusOr<v1::CorrectionMethod> ParseMethod(std::string_view name) {
  return Parse(kMethods, name, "method");
}
std::string TagName(v1::DatasetTag tag) { return NameOf(kTags, tag); }
absl::StatusOr<v1::DatasetTag> ParseTag(std::string_view name) {
  return Parse(kTags, name, "dataset tag");
}
std::string ModeName(v1::ArmMode mode) { return NameOf(kModes, mode); }
std::string SegmentName(v1::StepSegment segment) { return NameOf(kSegments, segment); }
std::string JobStateName(v1::JobState state) { return NameOf(kJobStates, state); }
absl::StatusOr<v1::JobState> ParseJobState(std::string_view name) {
  return Parse(kJobStates, name, "job state");
}

}  // namespace drc::console
