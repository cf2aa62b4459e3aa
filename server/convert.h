#ifndef DRC_SERVER_CONVERT_H_
#define DRC_SERVER_CONVERT_H_

// Validation of everything that arrives from outside, and conversion between the drc.v1 wire
// messages and storage's plain rows. Validators return INVALID_ARGUMENT with a message a person
// can act on; they never modify their input. All functions are pure and thread-safe.

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "drc/v1/arm_link.pb.h"
#include "drc/v1/episodes.pb.h"
#include "drc/v1/operator.pb.h"
#include "drc/v1/policies.pb.h"
#include "drc/v1/training.pb.h"
#include "storage/types.h"

namespace drc::server {

// Size limits on what the server accepts (message and frame sizes: proto/limits.h).
inline constexpr int kMaxIdLength = 128;
inline constexpr int kMaxImageFeatures = 4096;
// The largest step index of an episode: 2^24 steps are 46 hours at 100 Hz. A larger one is a
// client's bug (typically -1 sent as an unsigned number), not an episode.
inline constexpr uint32_t kMaxStepIndex = (1u << 24) - 1;
inline constexpr int kMaxStepsPerBatch = 10000;
inline constexpr int kMaxTextLength = 256;

// Arm ids: 1-64 characters of [A-Za-z0-9_.-].
absl::Status ValidateArmId(const std::string& arm_id);
// Episode ids, job ids and policy versions: 1-128 characters of [A-Za-z0-9_.-].
absl::Status ValidateId(const std::string& what, const std::string& id);

absl::Status ValidateHello(const v1::ArmHello& hello);
absl::Status ValidateTelemetry(const v1::Telemetry& telemetry);
absl::Status ValidateStep(const v1::StepRecord& step);
absl::Status ValidateEpisodeEvent(const v1::EpisodeEvent& event);
absl::Status ValidateOperatorInput(const v1::OperatorInput& input);
// An arm id and exactly one defined mode or episode command with its fields in range.
absl::Status ValidateCommandArm(const v1::CommandArmRequest& request);
// method in DRC/ABSOLUTE/TELEOP, decay_rate in [0, 1), motion_scale in (0, 10].
absl::Status ValidateArmParameters(const v1::ArmParameters& parameters);

storage::StepRow ToRow(const v1::StepRecord& step);
v1::StepRecord ToProto(const storage::StepRow& row);
storage::EpisodeStartRow ToRow(const std::string& episode_id, const std::string& arm_id,
                               const v1::EpisodeStart& start);
storage::EpisodeEndRow ToRow(const std::string& episode_id, const v1::EpisodeEnd& end);
v1::EpisodeSummary ToProto(const storage::EpisodeRow& row);
storage::EpisodeFilter ToFilter(const v1::EpisodeFilter& filter);
absl::Status ValidateFilter(const v1::EpisodeFilter& filter);
v1::PolicyInfo ToProto(const storage::PolicyRow& row);
storage::JobRow ToRow(const v1::TrainingJob& job);
v1::TrainingJob ToProto(const storage::JobRow& row);

}  // namespace drc::server

#endif  // DRC_SERVER_CONVERT_H_
