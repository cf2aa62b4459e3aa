#include "arm_agent/video/episode_recorder.h"

#include <fmt/format.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <system_error>

namespace drc::arm::video {
namespace {

constexpr int kPaneWidth = 320;
constexpr int kPaneHeight = 240;
constexpr int kScale = 2;

const cv::Scalar kPolicyColour(255, 200, 0);    // cyan-blue: what the policy asked for
const cv::Scalar kExecutedColour(0, 255, 255);  // yellow: what was executed
const cv::Scalar kCorrectionColour(255, 0, 255);
const cv::Scalar kMeasuredColour(255, 255, 255);

void Marker(cv::Mat& image, const TopProjector& projector, const Eigen::Vector3d& point,
            const cv::Scalar& colour, int marker) {
  const std::optional<cv::Point2d> pixel = projector(point);
  if (!pixel) return;
  cv::drawMarker(
      image, cv::Point(static_cast<int>(pixel->x * kScale), static_cast<int>(pixel->y * kScale)),
      colour, marker, 14, 2);
}

}  // namespace

struct EpisodeRecorder::Writer {
  cv::VideoWriter video;
};

absl::StatusOr<std::unique_ptr<EpisodeRecorder>> EpisodeRecorder::Open(
    const std::string& dir, const std::string& episode_id, double fps, TopProjector projector) {
  if (episode_id.empty() || episode_id.find('/') != std::string::npos || episode_id == "." ||
      episode_id == "..") {
    return absl::InvalidArgumentError("episode id must be a plain file name");
  }
  if (!(fps > 0.0)) return absl::InvalidArgumentError("fps must be positive");
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) return absl::InternalError("cannot create " + dir + ": " + error.message());
  auto recorder = std::unique_ptr<EpisodeRecorder>(new EpisodeRecorder());
  recorder->path_ = (std::filesystem::path(dir) / (episode_id + ".avi")).string();
  recorder->projector_ = std::move(projector);
  recorder->writer_ = std::make_unique<Writer>();
  const cv::Size size(2 * kPaneWidth * kScale, kPaneHeight * kScale);
  if (!recorder->writer_->video.open(recorder->path_, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                                     fps, size, true)) {
    return absl::InternalError("cannot open video " + recorder->path_);
  }
  return recorder;
}

EpisodeRecorder::~EpisodeRecorder() {
  if (writer_) writer_->video.release();
}

cv::Mat EpisodeRecorder::Compose(const CameraImages& images, const FrameOverlay& overlay,
                                 const TopProjector& projector) {
  cv::Mat frame(kPaneHeight * kScale, 2 * kPaneWidth * kScale, CV_8UC3, cv::Scalar::all(0));
  const auto paste = [&frame](const cv::Mat& image, int pane) {
    if (image.empty()) return;
    cv::Mat scaled;
    cv::resize(image, scaled, cv::Size(kPaneWidth * kScale, kPaneHeight * kScale), 0, 0,
               cv::INTER_NEAREST);
    scaled.copyTo(frame(cv::Rect(pane * kPaneWidth * kScale, 0, scaled.cols, scaled.rows)));
  };
  paste(images.top, 0);
  paste(images.wrist, 1);
  cv::Mat top = frame(cv::Rect(0, 0, kPaneWidth * kScale, kPaneHeight * kScale));
  if (projector) {
    if (overlay.measured_pose) {
      Marker(top, projector, overlay.measured_pose->translation_m, kMeasuredColour,
             cv::MARKER_CROSS);
    }
    if (overlay.policy_action) {
      Marker(top, projector, overlay.policy_action->pose.translation_m, kPolicyColour,
             cv::MARKER_TILTED_CROSS);
    }
    if (overlay.executed_action) {
      Marker(top, projector, overlay.executed_action->pose.translation_m, kExecutedColour,
             cv::MARKER_DIAMOND);
    }
    if (overlay.policy_action && !overlay.correction.IsZero()) {
      const Eigen::Vector3d from = overlay.policy_action->pose.translation_m;
      const std::optional<cv::Point2d> a = projector(from);
      const std::optional<cv::Point2d> b = projector(from + overlay.correction.translation_m);
      if (a && b) {
        cv::arrowedLine(top,
                        cv::Point(static_cast<int>(a->x * kScale), static_cast<int>(a->y * kScale)),
                        cv::Point(static_cast<int>(b->x * kScale), static_cast<int>(b->y * kScale)),
                        kCorrectionColour, 2, cv::LINE_AA, 0, 0.3);
      }
    }
  }
  std::string text = fmt::format("step {}  {}  {}", overlay.step, overlay.mode, overlay.phase);
  if (overlay.score >= 0.0) text += fmt::format("  score {:.1f}", overlay.score);
  const Eigen::Vector3d& c = overlay.correction.translation_m;
  if (!overlay.correction.IsZero()) {
    text +=
        fmt::format("  corr ({:+.1f},{:+.1f},{:+.1f}) mm", c.x() * 1e3, c.y() * 1e3, c.z() * 1e3);
  }
  cv::putText(frame, text, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar::all(0), 3,
              cv::LINE_AA);
  cv::putText(frame, text, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar::all(255),
              1, cv::LINE_AA);
  return frame;
}

absl::Status EpisodeRecorder::AddFrame(const CameraImages& images, const FrameOverlay& overlay) {
  if (!writer_) return absl::FailedPreconditionError("recorder closed");
  for (const cv::Mat* image : {&images.top, &images.wrist}) {
    if (image->empty()) continue;
    if (image->type() != CV_8UC3 || image->cols > kPaneWidth || image->rows > kPaneHeight) {
      return absl::InvalidArgumentError("frames must be CV_8UC3 of at most 320x240");
    }
  }
  writer_->video.write(Compose(images, overlay, projector_));
  ++frames_;
  return absl::OkStatus();
}

absl::Status EpisodeRecorder::Close() {
  if (!writer_) return absl::FailedPreconditionError("recorder already closed");
  writer_->video.release();
  writer_.reset();
  return absl::OkStatus();
}

}  // namespace drc::arm::video
