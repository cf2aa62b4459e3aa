#ifndef DRC_ARM_AGENT_SIM_CAMERA_MODEL_H_
#define DRC_ARM_AGENT_SIM_CAMERA_MODEL_H_

// Pinhole cameras of the simulated arm (docs/simulation.md, "Cameras"). Camera frames follow
// OpenCV: x right, y down, z forward; pixel centres at integer coordinates.
//
// Thread-safety: plain values.

#include <Eigen/Core>
#include <optional>

#include "arm_agent/perception/features.h"
#include "core/pose.h"

namespace drc::arm::sim {

inline constexpr int kImageWidth = 320;
inline constexpr int kImageHeight = 240;

struct PinholeCamera {
  int width = kImageWidth;
  int height = kImageHeight;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.5 * (kImageWidth - 1);
  double cy = 0.5 * (kImageHeight - 1);
  // Pose of the camera frame in the world.
  core::Pose world_from_camera;

  Eigen::Vector3d ToCamera(const Eigen::Vector3d& world_m) const;
  Eigen::Vector3d ToWorld(const Eigen::Vector3d& camera_m) const;
  // Pixel of a camera-frame point (z must be > 0).
  Eigen::Vector2d Project(const Eigen::Vector3d& camera_m) const;
  // Pixel of a world point; nullopt when it is not in front of the camera.
  std::optional<Eigen::Vector2d> ProjectWorld(const Eigen::Vector3d& world_m) const;
  // Unit direction, in the world, of the ray through a pixel.
  Eigen::Vector3d RayWorld(const Eigen::Vector2d& pixel) const;
  Eigen::Vector3d position_m() const { return world_from_camera.translation_m; }
};

// The fixed top camera: at (0, 0.20, 0.90) looking straight down, 60 degrees horizontal.
PinholeCamera TopCamera();

// The wrist camera for the actual TCP pose: 60 mm behind, 35 mm above, pitched 20 degrees down,
// 70 degrees horizontal.
PinholeCamera WristCamera(const core::Pose& tcp);
// The wrist camera's mount in the TCP frame.
core::Pose WristMount();

// The virtual camera behind the left (side = -1) or right (+1) mirror, with the strip's own
// intrinsics (width = strip_px, before the mirror flip).
PinholeCamera MirrorCamera(const PinholeCamera& wrist, const perception::MirrorGeometry& mirrors,
                           int side);

// The mirror geometry of the simulated wrist camera.
perception::MirrorGeometry SimMirrors();

}  // namespace drc::arm::sim

#endif  // DRC_ARM_AGENT_SIM_CAMERA_MODEL_H_
