#include "core/pose.h"

#include <cmath>

namespace drc::core {
namespace {
// Below this angle the series forms of sin(x)/x are used; they are exact to double precision.
constexpr double kSmallAngleRad = 1e-8;
}  // namespace

Eigen::Quaterniond ExpSO3(const Eigen::Vector3d& rotation_rad) {
  const double angle = rotation_rad.norm();
  const double half = 0.5 * angle;
  // sin(half)/angle, with its Taylor expansion near zero.
  const double k = angle < kSmallAngleRad ? 0.5 - angle * angle / 48.0 : std::sin(half) / angle;
  return Eigen::Quaterniond(std::cos(half), k * rotation_rad.x(), k * rotation_rad.y(),
                            k * rotation_rad.z());
}

Eigen::Vector3d LogSO3(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  // q and -q are the same rotation; pick w >= 0 so the angle lands in [0, pi].
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d xyz = q.vec();
  const double sin_half = xyz.norm();
  if (sin_half < kSmallAngleRad) return 2.0 * xyz;  // angle ≈ 2 sin(half).
  const double angle = 2.0 * std::atan2(sin_half, q.w());
  return xyz * (angle / sin_half);
}

Pose Compose(const Pose& a, const Pose& b) {
  Pose out;
  out.translation_m = a.translation_m + a.rotation * b.translation_m;
  out.rotation = (a.rotation * b.rotation).normalized();
  return out;
}

Pose Inverse(const Pose& pose) {
  Pose out;
  out.rotation = pose.rotation.conjugate().normalized();
  out.translation_m = -(out.rotation * pose.translation_m);
  return out;
}

Offset Log(const Pose& pose) { return Offset{pose.translation_m, LogSO3(pose.rotation)}; }

Pose Exp(const Offset& offset) { return Pose{offset.translation_m, ExpSO3(offset.rotation_rad)}; }

Pose ApplyOffset(const Offset& offset, const Pose& pose) {
  Pose out;
  out.translation_m = pose.translation_m + offset.translation_m;
  out.rotation = (ExpSO3(offset.rotation_rad) * pose.rotation).normalized();
  return out;
}

Pose RemoveOffset(const Offset& offset, const Pose& pose) {
  Offset inverse;
  inverse.translation_m = -offset.translation_m;
  inverse.rotation_rad = -offset.rotation_rad;
  return ApplyOffset(inverse, pose);
}

Offset OffsetBetween(const Pose& from, const Pose& to) {
  return Offset{to.translation_m - from.translation_m,
                LogSO3(to.rotation * from.rotation.conjugate())};
}

Offset ComposeOffsets(const Offset& first, const Offset& then) {
  return Offset{first.translation_m + then.translation_m,
                LogSO3(ExpSO3(then.rotation_rad) * ExpSO3(first.rotation_rad))};
}

Offset ScaleOffset(const Offset& offset, double s) {
  // The rotation vector is log R, so exp(s log R) is the rotation vector scaled by s. Scaling
  // the vector (not a matrix) keeps the axis and moves the angle along the geodesic.
  return Offset{s * offset.translation_m, s * offset.rotation_rad};
}

double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return LogSO3(a.conjugate() * b).norm();
}

bool IsFinite(const Pose& pose) {
  return pose.translation_m.allFinite() && pose.rotation.coeffs().allFinite();
}

bool IsFinite(const Offset& offset) {
  return offset.translation_m.allFinite() && offset.rotation_rad.allFinite();
}

}  // namespace drc::core
