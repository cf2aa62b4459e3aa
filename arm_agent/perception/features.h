#ifndef DRC_ARM_AGENT_PERCEPTION_FEATURES_H_
#define DRC_ARM_AGENT_PERCEPTION_FEATURES_H_

// Image features for the policy's observation, from a top camera and a wrist camera, that do not
// assume the object's colour: the object is found as the largest blob of pixels whose chroma
// (max(B,G,R) - min(B,G,R)) stands out from neutral fixtures (white board, grey floor and rope,
// black gripper). A raspberry, an orange or a green tomato and a red stain are all found the
// same way, so objects of unseen colours are seen. Works on any 8-bit BGR frames, real or
// rendered; nothing here knows about the simulator.
//
// Feature layout (kFeatureCount = 20 floats; u, v are normalised image coordinates,
// (pixel - centre) / (width / 2), so both lie in about [-1, 1]; sizes are in image widths):
//
//   0  top.visible        1 if a blob was found in the top image, else 0 (then 1..4 are 0)
//   1  top.u              blob centroid
//   2  top.v
//   3  top.diameter       equivalent diameter 2 sqrt(area / pi) / width
//   4  top.fill           blob area / bounding-box area (0.785 for a disc)
//   5  wrist.visible      the same for the wrist image's central region (between the mirror
//   6  wrist.u              strips), coordinates in the full wrist image
//   7  wrist.v
//   8  wrist.diameter
//   9  wrist.fill
//  10  mirror_left.visible  blob in the left mirror strip
//  11  mirror_left.u        centroid in the strip, normalised by the full image's centre/width
//  12  mirror_left.v
//  13  mirror_right.visible
//  14  mirror_right.u
//  15  mirror_right.v
//  16  mirror.depth_m     depth of the blob along the wrist camera's axis triangulated from the
//                         two mirror views (metres), 0 unless both mirrors see it
//  17  mirror.lateral_m   its x in the wrist camera frame (metres), 0 unless both see it
//  18  top.salient_fraction    fraction of the top image's pixels that are salient
//  19  wrist.salient_fraction  fraction of the wrist central region's pixels that are salient
//                              (falls as a stain is wiped away)
//
// Thread-safety: the functions are pure; concurrent calls are safe.

#include <array>
#include <opencv2/core/mat.hpp>

#include "absl/status/statusor.h"
#include "arm_agent/backend.h"
#include "core/observation.h"

namespace drc::arm::perception {

inline constexpr int kFeatureCount = 20;
static_assert(kFeatureCount <= core::kMaxImageFeatures);

enum FeatureIndex : int {
  kTopVisible = 0,
  kTopU = 1,
  kTopV = 2,
  kTopDiameter = 3,
  kTopFill = 4,
  kWristVisible = 5,
  kWristU = 6,
  kWristV = 7,
  kWristDiameter = 8,
  kWristFill = 9,
  kMirrorLeftVisible = 10,
  kMirrorLeftU = 11,
  kMirrorLeftV = 12,
  kMirrorRightVisible = 13,
  kMirrorRightU = 14,
  kMirrorRightV = 15,
  kMirrorDepth = 16,
  kMirrorLateral = 17,
  kTopSalientFraction = 18,
  kWristSalientFraction = 19,
};

// Two plane mirrors beside the wrist camera, seen in strips at the left and right edges of the
// wrist image (as in UMI and the paper). Each strip is the mirrored image of a virtual camera
// displaced by -baseline_m (left) or +baseline_m (right) along the camera's x axis, with the
// wrist camera's focal length and its principal point shifted so the two views converge at
// convergence_depth_m on the camera axis. strip_px = 0 means no mirrors.
struct MirrorGeometry {
  int strip_px = 64;
  double focal_px = 80.0;
  double baseline_m = 0.03;
  double convergence_depth_m = 0.08;

  // Principal point (x) of the left (side = -1) or right (+1) virtual camera in strip pixels,
  // before the mirror flip.
  double StripCx(int side) const {
    return 0.5 * (strip_px - 1) + side * focal_px * baseline_m / convergence_depth_m;
  }
};

struct PerceptionConfig {
  // A pixel is salient when its chroma is at least this (0..255).
  int chroma_threshold = 48;
  // Blobs smaller than this are noise.
  int min_blob_area_px = 3;
  MirrorGeometry mirrors;
};

using FeatureVector = std::array<float, kFeatureCount>;

// One blob found in an image region; coordinates in pixels of the region's image.
struct Blob {
  bool visible = false;
  double u_px = 0.0;
  double v_px = 0.0;
  double area_px = 0.0;
  double fill = 0.0;
  double salient_fraction = 0.0;
};

// The largest salient blob in `image` (CV_8UC3) within `region`.
Blob FindSalientBlob(const cv::Mat& image, const cv::Rect& region, const PerceptionConfig& config);

// The feature vector of the layout above. Errors: INVALID_ARGUMENT when an image is empty, not
// CV_8UC3, or the wrist image is narrower than two mirror strips.
absl::StatusOr<FeatureVector> ExtractFeatures(const CameraImages& images,
                                              const PerceptionConfig& config);

// The policy's observation: features plus the measured pose and opening, stamped with the
// state's time. Errors as ExtractFeatures.
absl::StatusOr<core::Observation> BuildObservation(const CameraImages& images,
                                                   const BackendState& state,
                                                   const PerceptionConfig& config);

}  // namespace drc::arm::perception

#endif  // DRC_ARM_AGENT_PERCEPTION_FEATURES_H_
