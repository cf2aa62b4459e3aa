#include "arm_agent/perception/features.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "core/status_macros.h"

namespace drc::arm::perception {
namespace {

absl::Status CheckImage(const cv::Mat& image, const char* name) {
  if (image.empty() || image.type() != CV_8UC3) {
    return absl::InvalidArgumentError(std::string(name) + " image must be a non-empty CV_8UC3");
  }
  return absl::OkStatus();
}

}  // namespace

Blob FindSalientBlob(const cv::Mat& image, const cv::Rect& region, const PerceptionConfig& config) {
  Blob blob;
  const cv::Rect roi = region & cv::Rect(0, 0, image.cols, image.rows);
  if (roi.area() == 0) return blob;
  const cv::Mat view = image(roi);
  cv::Mat mask(view.size(), CV_8U);
  int salient = 0;
  for (int y = 0; y < view.rows; ++y) {
    const cv::Vec3b* in = view.ptr<cv::Vec3b>(y);
    uint8_t* out = mask.ptr<uint8_t>(y);
    for (int x = 0; x < view.cols; ++x) {
      const int hi = std::max({in[x][0], in[x][1], in[x][2]});
      const int lo = std::min({in[x][0], in[x][1], in[x][2]});
      out[x] = hi - lo >= config.chroma_threshold ? 255 : 0;
      salient += out[x] != 0;
    }
  }
  blob.salient_fraction = static_cast<double>(salient) / roi.area();
  if (salient < config.min_blob_area_px) return blob;
  cv::Mat labels;
  cv::Mat stats;
  cv::Mat centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int best = 0;
  int best_area = 0;
  for (int label = 1; label < count; ++label) {
    const int area = stats.at<int>(label, cv::CC_STAT_AREA);
    if (area > best_area) {
      best_area = area;
      best = label;
    }
  }
  if (best == 0 || best_area < config.min_blob_area_px) return blob;
  blob.visible = true;
  blob.u_px = centroids.at<double>(best, 0) + roi.x;
  blob.v_px = centroids.at<double>(best, 1) + roi.y;
  blob.area_px = best_area;
  const double box_area = static_cast<double>(stats.at<int>(best, cv::CC_STAT_WIDTH)) *
                          stats.at<int>(best, cv::CC_STAT_HEIGHT);
  blob.fill = best_area / box_area;
  return blob;
}

absl::StatusOr<FeatureVector> ExtractFeatures(const CameraImages& images,
                                              const PerceptionConfig& config) {
  if (absl::Status status = CheckImage(images.top, "top"); !status.ok()) return status;
  if (absl::Status status = CheckImage(images.wrist, "wrist"); !status.ok()) return status;
  const int strip = config.mirrors.strip_px;
  if (strip < 0 || images.wrist.cols <= 2 * strip) {
    return absl::InvalidArgumentError("wrist image narrower than its two mirror strips");
  }
  FeatureVector features{};
  const auto put_blob = [&features](const Blob& blob, const cv::Mat& image, int first) {
    const double half_width = 0.5 * image.cols;
    features[first] = blob.visible ? 1.0f : 0.0f;
    if (!blob.visible) return;
    features[first + 1] = static_cast<float>((blob.u_px - 0.5 * (image.cols - 1)) / half_width);
    features[first + 2] = static_cast<float>((blob.v_px - 0.5 * (image.rows - 1)) / half_width);
    features[first + 3] =
        static_cast<float>(2.0 * std::sqrt(blob.area_px / std::numbers::pi) / image.cols);
    features[first + 4] = static_cast<float>(blob.fill);
  };

  const Blob top =
      FindSalientBlob(images.top, cv::Rect(0, 0, images.top.cols, images.top.rows), config);
  put_blob(top, images.top, kTopVisible);
  features[kTopSalientFraction] = static_cast<float>(top.salient_fraction);

  const cv::Mat& wrist = images.wrist;
  const Blob centre =
      FindSalientBlob(wrist, cv::Rect(strip, 0, wrist.cols - 2 * strip, wrist.rows), config);
  put_blob(centre, wrist, kWristVisible);
  features[kWristSalientFraction] = static_cast<float>(centre.salient_fraction);

  if (strip > 0) {
    const Blob left = FindSalientBlob(wrist, cv::Rect(0, 0, strip, wrist.rows), config);
    const Blob right =
        FindSalientBlob(wrist, cv::Rect(wrist.cols - strip, 0, strip, wrist.rows), config);
    const double half_width = 0.5 * wrist.cols;
    const double centre_u = 0.5 * (wrist.cols - 1);
    const double centre_v = 0.5 * (wrist.rows - 1);
    const auto put_mirror = [&](const Blob& blob, int first) {
      features[first] = blob.visible ? 1.0f : 0.0f;
      if (!blob.visible) return;
      features[first + 1] = static_cast<float>((blob.u_px - centre_u) / half_width);
      features[first + 2] = static_cast<float>((blob.v_px - centre_v) / half_width);
    };
    put_mirror(left, kMirrorLeftVisible);
    put_mirror(right, kMirrorRightVisible);
    if (left.visible && right.visible) {
      const MirrorGeometry& m = config.mirrors;
      // Undo the mirror flip to get each virtual camera's own pixel column.
      const double u_left = (strip - 1) - left.u_px;
      const double u_right = (strip - 1) - (right.u_px - (wrist.cols - strip));
      const double a_left = u_left - m.StripCx(-1);    // f (X + b) / Z
      const double a_right = u_right - m.StripCx(+1);  // f (X - b) / Z
      const double disparity = a_left - a_right;       // 2 f b / Z
      if (disparity > 0.0) {
        const double depth = 2.0 * m.focal_px * m.baseline_m / disparity;
        features[kMirrorDepth] = static_cast<float>(depth);
        features[kMirrorLateral] =
            static_cast<float>(0.5 * (a_left + a_right) * depth / m.focal_px);
      }
    }
  }
  return features;
}

absl::StatusOr<core::Observation> BuildObservation(const CameraImages& images,
                                                   const BackendState& state,
                                                   const PerceptionConfig& config) {
  DRC_ASSIGN_OR_RETURN(FeatureVector features, ExtractFeatures(images, config));
  core::Observation observation;
  observation.stamp_ns = state.stamp_ns;
  std::copy(features.begin(), features.end(), observation.image_features.begin());
  observation.feature_count = kFeatureCount;
  observation.gripper_pose = state.measured_pose;
  observation.gripper_opening = state.gripper_opening;
  return observation;
}

}  // namespace drc::arm::perception
