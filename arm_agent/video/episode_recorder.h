#ifndef DRC_ARM_AGENT_VIDEO_EPISODE_RECORDER_H_
#define DRC_ARM_AGENT_VIDEO_EPISODE_RECORDER_H_

// Writes one episode's camera views as a video a person can watch: the top and wrist images side
// by side (640x240), scaled up 2x (1280x480), with the policy's target, the executed target (after
// the correction) and the correction offset drawn into the top view, and a text line with the
// step, mode, phase and score. MJPG in an .avi container (OpenCV's built-in encoder, no codec
// packages needed): DIR/<episode_id>.avi.
//
// Not realtime: AddFrame encodes a JPEG (a few milliseconds); call it off the control thread or
// at a reduced rate. Thread-safety: one thread at a time.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "arm_agent/backend.h"
#include "core/pose.h"

namespace drc::arm::video {

// Projects a base-frame point into the top image (pixels); nullopt when it is not visible. A sim
// backend passes its top camera; a real arm its calibration; without one, no markers are drawn.
using TopProjector = std::function<std::optional<cv::Point2d>(const Eigen::Vector3d&)>;

struct FrameOverlay {
  int64_t step = 0;
  std::string mode;     // e.g. "policy", "drc", "absolute", "teleop"
  std::string phase;    // the backend's task phase, if any
  double score = -1.0;  // < 0: not scored yet
  std::optional<core::GripperAction> policy_action;
  std::optional<core::GripperAction> executed_action;
  // The correction applied this step (zero when none).
  core::Offset correction;
  std::optional<core::Pose> measured_pose;
};

class EpisodeRecorder {
 public:
  // Creates DIR if needed and opens DIR/<episode_id>.avi at `fps` frames per second.
  // Errors: INVALID_ARGUMENT for an empty or path-like id or fps <= 0; INTERNAL when the
  // directory or the file cannot be created.
  static absl::StatusOr<std::unique_ptr<EpisodeRecorder>> Open(const std::string& dir,
                                                               const std::string& episode_id,
                                                               double fps,
                                                               TopProjector projector = nullptr);
  ~EpisodeRecorder();
  EpisodeRecorder(const EpisodeRecorder&) = delete;
  EpisodeRecorder& operator=(const EpisodeRecorder&) = delete;

  // Appends one frame. Errors: INVALID_ARGUMENT when an image is not a CV_8UC3 of 320x240 or
  // smaller; FAILED_PRECONDITION after Close().
  absl::Status AddFrame(const CameraImages& images, const FrameOverlay& overlay);
  // Flushes and closes the file; further calls are FAILED_PRECONDITION.
  absl::Status Close();

  const std::string& path() const { return path_; }
  int frames() const { return frames_; }

  // The composed frame AddFrame writes (exposed for tests and live views).
  static cv::Mat Compose(const CameraImages& images, const FrameOverlay& overlay,
                         const TopProjector& projector);

 private:
  EpisodeRecorder() = default;

  struct Writer;
  std::unique_ptr<Writer> writer_;
  std::string path_;
  TopProjector projector_;
  int frames_ = 0;
};

}  // namespace drc::arm::video

#endif  // DRC_ARM_AGENT_VIDEO_EPISODE_RECORDER_H_
