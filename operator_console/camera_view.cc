#include "operator_console/camera_view.h"

#include <cstdlib>
#include <map>
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_format.h"

namespace drc::console {
namespace {

constexpr char kWindow[] = "drc-console: selected arm";

class OpenCvCameraView final : public CameraView {
 public:
  OpenCvCameraView() { cv::namedWindow(kWindow, cv::WINDOW_AUTOSIZE); }
  ~OpenCvCameraView() override { cv::destroyWindow(kWindow); }

  void Show(const v1::ArmState& arm) override {
    if (arm.arm_id() != arm_id_) {
      frames_.clear();
      arm_id_ = arm.arm_id();
    }
    const v1::Telemetry& t = arm.telemetry();
    for (const v1::CameraFrame& frame : t.frames()) {
      const std::vector<uchar> bytes(frame.jpeg().begin(), frame.jpeg().end());
      cv::Mat image = cv::imdecode(bytes, cv::IMREAD_COLOR);
      if (!image.empty()) frames_[frame.camera()] = image;
    }
    cv::Mat top = Frame("top");
    cv::Mat wrist = Frame("wrist");
    Overlay(top, t);
    cv::Mat both;
    cv::hconcat(top, wrist, both);
    cv::putText(both, absl::StrFormat("%s  %s", arm.arm_id(), t.pedal_held() ? "PEDAL HELD" : ""),
                cv::Point(8, both.rows - 8), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(255, 255, 255), 1);
    cv::imshow(kWindow, both);
    cv::waitKey(1);
  }

 private:
  cv::Mat Frame(const std::string& camera) const {
    auto it = frames_.find(camera);
    if (it != frames_.end()) return it->second.clone();
    cv::Mat blank(240, 320, CV_8UC3, cv::Scalar(40, 40, 40));
    cv::putText(blank, "no " + camera + " frame yet", cv::Point(60, 120), cv::FONT_HERSHEY_SIMPLEX,
                0.5, cv::Scalar(200, 200, 200), 1);
    return blank;
  }

  static void Overlay(cv::Mat& image, const v1::Telemetry& t) {
    const cv::Point centre(image.cols / 2, image.rows / 2);
    const v1::Offset6& o = t.offset();
    // Image right = arm -y, image up = arm +x (looking down on the work area).
    const cv::Point tip(centre.x - static_cast<int>(o.dy_m() * 2000.0),
                        centre.y - static_cast<int>(o.dx_m() * 2000.0));
    cv::circle(image, centre, 4, cv::Scalar(0, 255, 255), 1);
    cv::arrowedLine(image, centre, tip, cv::Scalar(0, 0, 255), 2);
    const v1::Pose& policy = t.policy_action().pose();
    const v1::Pose& executed = t.executed_action().pose();
    cv::putText(image,
                absl::StrFormat("policy %.0f %.0f %.0f mm", policy.x_m() * 1e3, policy.y_m() * 1e3,
                                policy.z_m() * 1e3),
                cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 255, 255), 1);
    cv::putText(image,
                absl::StrFormat("exec   %.0f %.0f %.0f mm", executed.x_m() * 1e3,
                                executed.y_m() * 1e3, executed.z_m() * 1e3),
                cv::Point(6, 32), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 0), 1);
    cv::putText(image,
                absl::StrFormat("offset %.1f %.1f %.1f mm  s %.2f", o.dx_m() * 1e3, o.dy_m() * 1e3,
                                o.dz_m() * 1e3, t.decay_factor()),
                cv::Point(6, 48), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 255), 1);
  }

  std::string arm_id_;
  std::map<std::string, cv::Mat> frames_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<CameraView>> OpenCameraView() {
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((display == nullptr || *display == '\0') && (wayland == nullptr || *wayland == '\0')) {
    return absl::FailedPreconditionError("--view needs a display (DISPLAY is not set)");
  }
  return std::unique_ptr<CameraView>(new OpenCvCameraView());
}

}  // namespace drc::console
