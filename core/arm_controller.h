#ifndef DRC_CORE_ARM_CONTROLLER_H_
#define DRC_CORE_ARM_CONTROLLER_H_

// One control step of an arm, everything the core decides: which policy action applies (chunk
// executor), whether the operator's pedal counts (watchdog, mode machine), the corrected target
// (correction law), what the arm may execute (safety limiter), and the intervention count.
// It performs no I/O and no heap allocation per step; the arm agent feeds it operator samples
// and policy chunks and sends the executed target to the backend.

#include <cstdint>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/chunk_executor.h"
#include "core/correction.h"
#include "core/intervention.h"
#include "core/mode_machine.h"
#include "core/observation.h"
#include "core/operator_input.h"
#include "core/safety_limiter.h"
#include "core/watchdog.h"

namespace drc::core {

struct ControllerConfig {
  double period_s = 0.1;
  SafetyLimits limits;
  ChunkConfig chunk;
  InputLimits input;
  int64_t stale_input_timeout_ns = StaleInputWatchdog::kDefaultTimeoutNs;
  // Parameters until the operator changes them.
  CorrectionParams initial_params;

  // INVALID_ARGUMENT naming the first bad field.
  absl::Status Validate() const;
};

// Everything about one executed control step (what the arm records).
struct ControlStep {
  int64_t step = 0;
  int64_t now_ns = 0;
  // The policy's target a_t; invalid when no policy drives (teleop, hold, no chunk yet).
  GripperAction policy_action;
  bool policy_action_valid = false;
  Offset offset;
  double decay_factor = 0.0;
  // a'_t after the correction and the limiter: what the arm executes.
  GripperAction executed;
  bool pedal_held = false;
  ArmMode mode = ArmMode::kHold;
  CorrectionMethod method = CorrectionMethod::kDrc;
  SafetyReport safety;
  bool chunk_boundary = false;
  bool chunk_starved = false;
};

// Not thread-safe: owned by the control-loop thread.
class ArmController {
 public:
  // `config` must pass Validate() (aborts otherwise: a controller with bad limits is a bug).
  explicit ArmController(const ControllerConfig& config);
  ArmController(const ArmController&) = delete;
  ArmController& operator=(const ArmController&) = delete;

  // Begins an episode from the measured start pose: counters, offsets and chunks reset; mode
  // TELEOP when the current method is teleop, AUTONOMOUS otherwise (unless in ESTOP, which only
  // a reset leaves). A pedal held down across the start moves nothing until the operator has
  // released it and pressed again: its handle displacement belongs to the last episode (carried
  // over, it would jump the new episode's first target by up to the offset cap).
  // The start's rotation is normalized, its position clamped into the workspace box and its
  // opening into [0, 1]. INVALID_ARGUMENT, and nothing changes, when `start` names no pose (a
  // non-finite value or a quaternion of norm about 0: a backend's bad reading), since every
  // later target is limited relative to it.
  absl::Status StartEpisode(const GripperAction& start, int64_t now_ns);

  // An operator sample that arrived at now_ns. Rejected samples change nothing. The next step
  // uses the latest sample; a release between two steps is not lost when the pedal is down
  // again by then: that step starts a new press (HandleSample::new_press). Nor is a re-grip
  // (HandleSample::indexing): that step holds the correction, and the next one moves from it.
  InputVerdict OnOperatorSample(OperatorSample sample, int64_t now_ns);

  // Sets method, decay rate and motion scale (e.g. from the server's per-arm parameters or an
  // episode command). Like a method change in an operator sample, it waits while the pedal is
  // held: false (and nothing changed) then. INVALID_ARGUMENT for out-of-range values.
  absl::StatusOr<bool> SetParams(const CorrectionParams& params);

  // The link to the operator is gone: the pedal counts as released at once.
  void ReleasePedal();

  // Hold, resume, estop, reset estop. FAILED_PRECONDITION for an illegal transition.
  absl::Status ApplyModeEvent(ModeEvent event);

  // Runs step number step_index() at now_ns and advances.
  ControlStep Step(int64_t now_ns);

  ChunkExecutor& chunks() { return chunks_; }
  const InterventionCounter& interventions() const { return interventions_; }
  ArmMode mode() const { return modes_.mode(); }
  const CorrectionParams& params() const { return params_; }
  int64_t step_index() const { return step_; }
  const GripperAction& last_executed() const { return last_executed_; }
  const SafetyLimiter& limiter() const { return limiter_; }

 private:
  void ApplyMethod(CorrectionMethod method);

  ControllerConfig config_;
  SafetyLimiter limiter_;
  CorrectionLaw law_;
  ChunkExecutor chunks_;
  StaleInputWatchdog watchdog_;
  OperatorInputFilter input_filter_;
  ModeMachine modes_;
  InterventionCounter interventions_;
  CorrectionParams params_;
  HandleSample latest_input_;
  // The pedal was down when the episode started and has not been seen up since.
  bool pedal_needs_release_ = false;
  // A released sample, and an indexing sample with the pedal, arrived since the last step.
  bool released_since_step_ = false;
  bool indexed_since_step_ = false;
  GripperAction last_executed_;
  // The policy's last target before any correction (the start pose before the first chunk).
  GripperAction policy_base_;
  int64_t step_ = 0;
};

}  // namespace drc::core

#endif  // DRC_CORE_ARM_CONTROLLER_H_
