#ifndef DRC_STORAGE_TYPES_H_
#define DRC_STORAGE_TYPES_H_

// Plain rows of the episode store. These mirror the drc.v1 wire messages field for field but
// carry no protobuf dependency; server/ converts between the two. Enum-valued fields hold the
// numeric value of the drc.v1 enum named in the comment (0 = UNSPECIFIED). All types are plain
// values, safe to copy and move between threads.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace drc::storage {

struct PoseValue {
  double x_m = 0, y_m = 0, z_m = 0;
  double qw = 1, qx = 0, qy = 0, qz = 0;
};

struct ActionValue {
  PoseValue pose;
  double gripper_opening = 0;
};

struct OffsetValue {
  double dx_m = 0, dy_m = 0, dz_m = 0;
  double rx_rad = 0, ry_rad = 0, rz_rad = 0;
};

// One JPEG camera frame recorded with a step.
struct FrameValue {
  std::string camera;
  uint32_t width_px = 0;
  uint32_t height_px = 0;
  std::string jpeg;
};

// Bits of StepRow::safety_flags, one per drc.v1.SafetyReport field.
inline constexpr uint32_t kSafetyInputRejectedNonFinite = 1u << 0;
inline constexpr uint32_t kSafetyOffsetTranslationClamped = 1u << 1;
inline constexpr uint32_t kSafetyOffsetRotationClamped = 1u << 2;
inline constexpr uint32_t kSafetySpeedClamped = 1u << 3;
inline constexpr uint32_t kSafetyWorkspaceClamped = 1u << 4;

// Everything recorded for one control step (drc.v1.StepRecord). The stored fields, their
// columns and their wire fields are listed once, in storage/step_fields.def.
struct StepRow {
  std::string episode_id;
  uint32_t step_index = 0;
  int64_t stamp_ns = 0;
  // Observation.
  std::vector<float> image_features;
  PoseValue gripper_pose;
  double gripper_opening = 0;
  std::vector<FrameValue> frames;
  // Policy target a_t, offset v and its decay factor, executed a'_t.
  ActionValue policy_action;
  OffsetValue offset;
  double decay_factor = 0;
  ActionValue executed_action;
  bool pedal_held = false;
  int mode = 0;    // drc.v1.ArmMode
  int method = 0;  // drc.v1.CorrectionMethod
  std::string policy_version;
  uint32_t safety_flags = 0;  // kSafety* bits
  // drc.v1.StepSegment (core::StepSegment). Computed by the store on insert from pedal_held,
  // method and decay_factor; what a caller sets here is ignored.
  int segment = 0;
  // No policy drove the step (teleop, hold, no chunk yet): policy_action repeats executed_action.
  bool policy_action_missing = false;
  // The arm that sent the step (the authenticated stream's), checked against the episode's
  // owner on insert and not stored per step; empty = not checked (tools, tests).
  std::string sender_arm_id;
};

// The identity of a step.
struct StepKey {
  std::string episode_id;
  uint32_t step_index = 0;
  bool operator==(const StepKey&) const = default;
};

// What InsertSteps did with a batch. `durable` lists every step that is in the store once the
// surrounding transaction commits: the ones inserted now and the ones that were already there.
struct StepInsertResult {
  std::vector<StepKey> durable;
  uint64_t inserted = 0;
  uint64_t duplicates = 0;
  // Steps refused for good (with why): the store will never take them as they are (a step for
  // another arm's episode). The others of the batch are stored.
  std::vector<std::pair<StepKey, std::string>> rejected;
  // Steps not stored for a passing reason (an I/O error, a full disk; with why): a resend of
  // the same step may succeed, so they are neither acknowledged nor rejected.
  std::vector<std::pair<StepKey, std::string>> failed;
};

// The operator's marks an episode can carry ("" clears one).
inline bool IsOperatorOutcome(const std::string& mark) {
  return mark.empty() || mark == "success" || mark == "partial" || mark == "failure";
}

struct EpisodeStartRow {
  std::string episode_id;
  std::string arm_id;
  std::string task;
  std::string object;
  std::string policy_version;
  int method = 0;  // drc.v1.CorrectionMethod
  double decay_rate = 0;
  int dataset_tag = 0;  // drc.v1.DatasetTag
  int32_t round = 0;
  uint64_t seed = 0;
  int64_t start_ns = 0;
  std::string label;
};

struct EpisodeEndRow {
  std::string episode_id;
  double score = 0;
  // The counts the arm reported; the store keeps them for diagnosis but answers queries with
  // counts computed from the stored steps.
  uint32_t reported_step_count = 0;
  uint32_t reported_intervention_steps = 0;
  int64_t end_ns = 0;
  std::string outcome;
  std::string failure;
};

// An episode as queries return it (drc.v1.EpisodeSummary).
struct EpisodeRow {
  EpisodeStartRow start;
  bool ended = false;
  double score = -1;  // -1 while running
  std::string outcome;
  // The backend's failure cause (drc.v1.EpisodeEnd.failure); "" for a success or unknown.
  std::string failure;
  int64_t end_ns = 0;
  uint32_t reported_step_count = 0;
  uint32_t reported_intervention_steps = 0;
  // An operator's mark ("success", "partial", "failure"; "" = none); it wins over `score`.
  std::string operator_outcome;
  // Computed from the stored steps: all of them, those with the pedal held, and per segment.
  uint32_t step_count = 0;
  uint32_t intervention_steps = 0;
  uint32_t held_steps = 0;
  uint32_t decaying_steps = 0;
  uint32_t takeover_steps = 0;
  // The outcome that counts: the mark's 1 / 0.5 / 0, else the score (-1 while running).
  double outcome_score = -1;
  double intervention_rate() const {
    return step_count == 0 ? 0.0 : static_cast<double>(intervention_steps) / step_count;
  }
};

// Unset fields match everything (drc.v1.EpisodeFilter).
struct EpisodeFilter {
  std::vector<std::string> episode_ids;
  std::string arm_id;
  std::string task;
  std::string object;
  std::string policy_version;
  int method = 0;
  int dataset_tag = 0;
  std::optional<int32_t> round;
  std::optional<double> min_score;
  std::optional<double> max_score;
  // Ended episodes whose outcome_score() is at least this.
  std::optional<double> min_outcome_score;
  std::string label;
  bool ended_only = false;
};

struct InterventionStat {
  std::string task;
  int32_t round = 0;
  int method = 0;
  uint32_t episodes = 0;
  double mean_rate = 0;
  double std_rate = 0;  // sample standard deviation (n - 1); 0 for one episode
};

struct SuccessStat {
  std::string task;
  std::string policy_version;
  std::string object;
  uint32_t trials = 0;
  double mean_score = 0;
  double full_success_fraction = 0;
};

struct Stats {
  std::vector<InterventionStat> intervention;
  std::vector<SuccessStat> success;
};

struct PolicyRow {
  std::string version;
  std::string parent_version;
  std::string training_job_id;
  std::string sha256_hex;
  uint64_t size_bytes = 0;
  std::string model;
  std::string task;
  int64_t created_ns = 0;
  std::map<std::string, double> metrics;
  // The artifact bytes; filled only by GetPolicy(..., with_artifact = true) and by writers.
  std::string artifact;
};

// A training job. dataset_json and config_json are opaque to the store (the server keeps the
// drc.v1 DatasetSpec / TrainingConfig there in protobuf's JSON form).
struct JobRow {
  std::string job_id;
  int state = 0;  // drc.v1.JobState
  std::string trigger;
  std::string task;
  std::string base_policy_version;
  bool deploy_on_success = false;
  std::string dataset_json;
  std::string config_json;
  uint32_t epoch = 0;
  uint32_t total_epochs = 0;
  double loss = 0;
  double eta_s = 0;
  std::string result_policy_version;
  std::string error;
  int64_t created_ns = 0;
  int64_t started_ns = 0;
  int64_t finished_ns = 0;
};

struct ArmRow {
  std::string arm_id;
  std::string backend;
  std::string task;
  std::string object;
  std::vector<std::string> capabilities;
  uint64_t boot_id = 0;
  int64_t first_seen_ns = 0;
  int64_t last_seen_ns = 0;
  // Correction parameters the operator set (drc.v1.ArmParameters).
  int method = 0;
  double decay_rate = 0;
  double motion_scale = 0;
};

// Which policy version each arm should run and has confirmed.
struct RolloutRow {
  std::string arm_id;
  std::string desired_version;
  std::string acked_version;
  std::string pending_version;
  std::string error;
  int64_t updated_ns = 0;
};

// Who did what to which arm, when (pedal presses, control changes, commands, deploys).
struct AuditRow {
  int64_t id = 0;  // assigned by the store
  int64_t stamp_ns = 0;
  std::string actor;
  std::string arm_id;
  std::string action;
  std::string detail;
};

}  // namespace drc::storage

#endif  // DRC_STORAGE_TYPES_H_
