#include "arm_agent/sim/camera_model.h"

#include <cmath>
#include <numbers>

namespace drc::arm::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double FocalForFov(double horizontal_fov_rad) {
  return 0.5 * kImageWidth / std::tan(0.5 * horizontal_fov_rad);
}

Eigen::Quaterniond FromColumns(const Eigen::Vector3d& x, const Eigen::Vector3d& y,
                               const Eigen::Vector3d& z) {
  Eigen::Matrix3d rotation;
  rotation.col(0) = x;
  rotation.col(1) = y;
  rotation.col(2) = z;
  return Eigen::Quaterniond(rotation).normalized();
}

}  // namespace

Eigen::Vector3d PinholeCamera::ToCamera(const Eigen::Vector3d& world_m) const {
  return world_from_camera.rotation.inverse() * (world_m - world_from_camera.translation_m);
}

Eigen::Vector3d PinholeCamera::ToWorld(const Eigen::Vector3d& camera_m) const {
  return world_from_camera.rotation * camera_m + world_from_camera.translation_m;
}

Eigen::Vector2d PinholeCamera::Project(const Eigen::Vector3d& camera_m) const {
  return Eigen::Vector2d(cx + fx * camera_m.x() / camera_m.z(),
                         cy + fy * camera_m.y() / camera_m.z());
}

std::optional<Eigen::Vector2d> PinholeCamera::ProjectWorld(const Eigen::Vector3d& world_m) const {
  const Eigen::Vector3d camera_m = ToCamera(world_m);
  if (camera_m.z() <= 1e-6) return std::nullopt;
  return Project(camera_m);
}

Eigen::Vector3d PinholeCamera::RayWorld(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector3d camera((pixel.x() - cx) / fx, (pixel.y() - cy) / fy, 1.0);
  return (world_from_camera.rotation * camera).normalized();
}

PinholeCamera TopCamera() {
  PinholeCamera camera;
  camera.fx = camera.fy = FocalForFov(60.0 * kDeg);
  camera.world_from_camera.translation_m = Eigen::Vector3d(0.0, 0.20, 0.90);
  camera.world_from_camera.rotation =
      FromColumns(Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitZ());
  return camera;
}

core::Pose WristMount() {
  const double pitch = 20.0 * kDeg;
  core::Pose mount;
  mount.translation_m = Eigen::Vector3d(0.0, -0.060, 0.035);
  mount.rotation = FromColumns(Eigen::Vector3d::UnitX(),
                               Eigen::Vector3d(0.0, -std::sin(pitch), -std::cos(pitch)),
                               Eigen::Vector3d(0.0, std::cos(pitch), -std::sin(pitch)));
  return mount;
}

PinholeCamera WristCamera(const core::Pose& tcp) {
  PinholeCamera camera;
  camera.fx = camera.fy = FocalForFov(70.0 * kDeg);
  camera.world_from_camera = core::Compose(tcp, WristMount());
  return camera;
}

perception::MirrorGeometry SimMirrors() {
  perception::MirrorGeometry mirrors;
  mirrors.strip_px = 64;
  mirrors.focal_px = 80.0;
  mirrors.baseline_m = 0.03;
  mirrors.convergence_depth_m = 0.08;
  return mirrors;
}

PinholeCamera MirrorCamera(const PinholeCamera& wrist, const perception::MirrorGeometry& mirrors,
                           int side) {
  PinholeCamera camera = wrist;
  camera.width = mirrors.strip_px;
  camera.fx = camera.fy = mirrors.focal_px;
  camera.cx = mirrors.StripCx(side);
  camera.world_from_camera.translation_m =
      wrist.ToWorld(Eigen::Vector3d(side * mirrors.baseline_m, 0.0, 0.0));
  return camera;
}

}  // namespace drc::arm::sim
