#ifndef DRC_CORE_POSE_H_
#define DRC_CORE_POSE_H_

// Rigid transforms and 6-DoF offsets: the geometry every correction law is written in.
//
// Conventions: poses are expressed in the arm's base frame; translations are in metres and
// rotations are unit quaternions or rotation vectors (axis times angle, radians). All types are
// plain values, safe to copy between threads; no function here allocates.

#include <Eigen/Geometry>

namespace drc::core {

// A pose in SE(3).
struct Pose {
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();

  static Pose Identity() { return Pose{}; }
};

// A 6-DoF displacement: translation plus rotation vector. Offsets act on poses in the base
// frame: the translation is added and the rotation is composed on the left (see ApplyOffset).
struct Offset {
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();

  static Offset Zero() { return Offset{}; }
  bool IsZero() const { return translation_m.isZero(0.0) && rotation_rad.isZero(0.0); }
};

// One 7-DoF action: a gripper pose plus the gripper opening (0 = closed, 1 = open).
struct GripperAction {
  Pose pose;
  double gripper_opening = 1.0;
};

// SO(3) exponential: the rotation of angle |v| about axis v/|v|. Exact for small angles too.
Eigen::Quaterniond ExpSO3(const Eigen::Vector3d& rotation_rad);

// SO(3) logarithm: the rotation vector of q with angle in [0, pi]. q need not be normalised.
Eigen::Vector3d LogSO3(const Eigen::Quaterniond& q);

// a ∘ b: the transform that applies b first, then a.
Pose Compose(const Pose& a, const Pose& b);
Pose Inverse(const Pose& pose);

// SE(3) log/exp with a decoupled (translation, rotation vector) tangent. This is the
// parameterisation the correction laws use: translation and rotation decay independently.
Offset Log(const Pose& pose);
Pose Exp(const Offset& offset);

// v ∘ a as DESIGN.md defines it: translation added, rotation composed on the left, so the
// gripper rotates about its own position by the offset's rotation expressed in the base frame.
Pose ApplyOffset(const Offset& offset, const Pose& pose);

// The pose p with ApplyOffset(offset, p) == pose: the offset taken out again.
Pose RemoveOffset(const Offset& offset, const Pose& pose);

// The offset that ApplyOffset would need to move `from` onto `to`.
Offset OffsetBetween(const Pose& from, const Pose& to);

// Offset composition: first a, then b (translations add, rotations compose: R_b R_a).
Offset ComposeOffsets(const Offset& first, const Offset& then);

// The offset scaled along the geodesic: translation times s, rotation exp(s log R).
// For s in [0, 1] this keeps the rotation axis and scales the angle.
Offset ScaleOffset(const Offset& offset, double s);

// Angle between two rotations, in [0, pi].
double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

bool IsFinite(const Pose& pose);
bool IsFinite(const Offset& offset);

}  // namespace drc::core

#endif  // DRC_CORE_POSE_H_
