#ifndef DRC_ARM_AGENT_BACKEND_H_
#define DRC_ARM_AGENT_BACKEND_H_

// The robot behind drc-arm. A backend follows the ros2_control hardware lifecycle:
//
//   Configure()  connect to the hardware; state can be read afterwards
//   Activate()   the arm may move; Read()/Write() are called once per control cycle
//   Deactivate() the arm stops and holds; Activate() may follow again
//   Shutdown()   release the hardware; nothing may follow
//
// Calls marked REALTIME run on the control-loop thread every cycle: they must not block, allocate
// after warm-up, or log above debug. The others are non-realtime and may take as long as they
// need. See docs/backends.md for how to add a backend.

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/pose.h"

namespace drc::arm {

// What the backend measures each cycle.
struct BackendState {
  // The backend's clock (simulated time for sim).
  int64_t stamp_ns = 0;
  // Measured gripper pose and opening (0 closed, 1 open).
  core::Pose measured_pose;
  double gripper_opening = 1.0;
};

// How to set up the scene for a new episode.
struct EpisodeSetup {
  // Object to work on (harvest: raspberry, orange_tomato, green_tomato; wipe: stain); "" = the
  // backend's default.
  std::string object;
  uint64_t seed = 0;
  // Episode time limit in the backend's time; the paper allows one minute.
  double time_limit_s = 60.0;
};

// The backend's own judgement of the running episode, when it can make one (the sim scores
// episodes; a real arm usually cannot and returns nullopt so the operator scores it).
struct TaskStatus {
  bool done = false;
  // 1 full success, 0.5 partial, 0 failure (valid once done).
  double score = 0.0;
  // "success", "partial", "failed" or "timeout" once done; "" before.
  std::string outcome;
  // Why an episode that did not fully succeed went wrong, when the backend can tell (the sim;
  // docs/simulation.md, "Failure taxonomy"): harvest "misaligned_grasp", "early_close",
  // "missed_fruit",
  // "stem_tear", "released_hooked", "rehooked", "dropped"; wipe "miss", "shallow_contact"; both
  // "timeout" when nothing else happened; "" for a success and before the end.
  std::string failure;
  // Current phase name and fraction of the task done, for the operator's view.
  std::string phase;
  double progress = 0.0;
};

// Simulation-only ground truth (never available from a real arm).
struct SimGroundTruth {
  core::Pose object_pose;
  // Error that matters in the current phase (harvest: grasp misalignment; wipe: tip to stain).
  double task_error_m = 0.0;
  // Where an ideal expert would put the gripper now.
  core::Pose desired_pose;
  // Commanded-minus-actual pose caused by backlash and rail deformation.
  core::Offset pose_error;
  // True when the episode is heading for failure without help.
  bool failing = false;
};

// Two 320x240 BGR images (CV_8UC3).
struct CameraImages {
  int64_t stamp_ns = 0;
  cv::Mat top;
  cv::Mat wrist;
};

// Thread-safety: a backend is driven by one thread at a time (the arm agent's control loop);
// it is not safe for concurrent use.
class ArmBackend {
 public:
  virtual ~ArmBackend() = default;

  // Backend name for hello and telemetry, e.g. "sim".
  virtual std::string name() const = 0;
  // Capability flags, e.g. "ground_truth", "camera_top", "camera_wrist".
  virtual std::vector<std::string> capabilities() const = 0;

  // Lifecycle (non-realtime). Each returns FAILED_PRECONDITION when called out of order.
  virtual absl::Status Configure() = 0;
  virtual absl::Status Activate() = 0;
  virtual absl::Status Deactivate() = 0;
  virtual absl::Status Shutdown() = 0;

  // Prepares a new episode (non-realtime): the sim resets its world from the seed; a real arm
  // would move to its start pose. Only while active.
  virtual absl::Status StartEpisode(const EpisodeSetup& setup) = 0;

  // REALTIME. The measured state now.
  virtual absl::StatusOr<BackendState> Read() = 0;
  // REALTIME. Commands the next target; the sim advances its world by period_s, a real arm lets
  // the period pass on its own clock. The target has already passed the safety limiter.
  virtual absl::Status Write(const core::GripperAction& target, double period_s) = 0;

  // Camera frames of the current state (non-realtime: rendering or capture takes milliseconds).
  virtual absl::StatusOr<CameraImages> Capture() = 0;

  // The backend's judgement of the episode, or nullopt when it cannot judge.
  virtual std::optional<TaskStatus> Task() const = 0;
  // Ground truth for simulated backends; nullopt for real ones.
  virtual std::optional<SimGroundTruth> GroundTruth() const { return std::nullopt; }
};

}  // namespace drc::arm

#endif  // DRC_ARM_AGENT_BACKEND_H_
