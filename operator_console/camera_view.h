#ifndef DRC_OPERATOR_CONSOLE_CAMERA_VIEW_H_
#define DRC_OPERATOR_CONSOLE_CAMERA_VIEW_H_

// `operate --view`: an OpenCV window with the selected arm's two camera images (the JPEG
// frames its telemetry carries at a reduced rate) and, drawn over them, the policy's target,
// the executed target and the correction offset. The console has no camera calibration, so the
// overlay is a schematic: an arrow from the image centre for the offset's x/y (1 px per 0.5 mm)
// and the numbers in millimetres. Built only with OpenCV highgui; needs a display.
//
// Thread-safety: one thread (the one that owns the window).

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "drc/v1/operator.pb.h"

namespace drc::console {

class CameraView {
 public:
  virtual ~CameraView() = default;
  // Shows the arm's newest frames (kept from earlier views when this one has none).
  virtual void Show(const v1::ArmState& arm) = 0;
};

// FAILED_PRECONDITION when there is no display or OpenCV was built without highgui.
absl::StatusOr<std::unique_ptr<CameraView>> OpenCameraView();

}  // namespace drc::console

#endif  // DRC_OPERATOR_CONSOLE_CAMERA_VIEW_H_
