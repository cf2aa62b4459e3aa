#include "core/pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace drc::core {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d RandomVector(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Eigen::Vector3d(u(rng), u(rng), u(rng));
}

Pose RandomPose(std::mt19937_64& rng) {
  return Pose{RandomVector(rng, 0.5), ExpSO3(RandomVector(rng, 1.5))};
}

void ExpectPoseNear(const Pose& a, const Pose& b, double tol) {
  EXPECT_LT((a.translation_m - b.translation_m).norm(), tol);
  EXPECT_LT(AngleBetween(a.rotation, b.rotation), tol);
}

TEST(PoseTest, ExpOfZeroIsIdentity) {
  const Eigen::Quaterniond q = ExpSO3(Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(q.w(), 1.0);
  EXPECT_DOUBLE_EQ(q.vec().norm(), 0.0);
}

TEST(PoseTest, ExpIsRotationAboutAxisByAngle) {
  const Eigen::Quaterniond q = ExpSO3(Eigen::Vector3d(0, 0, kPi / 2));
  const Eigen::Vector3d x_rotated = q * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x_rotated.x(), 0.0, 1e-12);
  EXPECT_NEAR(x_rotated.y(), 1.0, 1e-12);
}

TEST(PoseTest, LogInvertsExpOverRandomRotations) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 1000; ++i) {
    Eigen::Vector3d v = RandomVector(rng, 1.8);  // norm < pi
    if (v.norm() >= kPi) continue;
    EXPECT_LT((LogSO3(ExpSO3(v)) - v).norm(), 1e-9) << v.transpose();
  }
}

TEST(PoseTest, LogOfTinyRotationIsAccurate) {
  const Eigen::Vector3d v(1e-10, -2e-10, 3e-10);
  EXPECT_LT((LogSO3(ExpSO3(v)) - v).norm(), 1e-20);
}

TEST(PoseTest, LogPicksTheShortRotationForNegatedQuaternion) {
  const Eigen::Vector3d v(0.3, 0.0, 0.0);
  Eigen::Quaterniond q = ExpSO3(v);
  q.coeffs() = -q.coeffs();
  EXPECT_LT((LogSO3(q) - v).norm(), 1e-12);
}

TEST(PoseTest, ComposeWithInverseIsIdentity) {
  std::mt19937_64 rng(11);
  for (int i = 0; i < 200; ++i) {
    const Pose p = RandomPose(rng);
    ExpectPoseNear(Compose(p, Inverse(p)), Pose::Identity(), 1e-9);
    ExpectPoseNear(Compose(Inverse(p), p), Pose::Identity(), 1e-9);
  }
}

TEST(PoseTest, ComposeIsAssociative) {
  std::mt19937_64 rng(12);
  for (int i = 0; i < 200; ++i) {
    const Pose a = RandomPose(rng), b = RandomPose(rng), c = RandomPose(rng);
    ExpectPoseNear(Compose(Compose(a, b), c), Compose(a, Compose(b, c)), 1e-9);
  }
}

TEST(PoseTest, SeLogExpRoundTrip) {
  std::mt19937_64 rng(13);
  for (int i = 0; i < 200; ++i) {
    const Pose p = RandomPose(rng);
    ExpectPoseNear(Exp(Log(p)), p, 1e-9);
  }
}

TEST(PoseTest, ApplyOffsetAddsTranslationAndRotatesInPlace) {
  Pose pose{Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Quaterniond::Identity()};
  Offset offset{Eigen::Vector3d(0.01, 0.0, -0.02), Eigen::Vector3d(0, 0, 0.2)};
  const Pose out = ApplyOffset(offset, pose);
  EXPECT_LT((out.translation_m - Eigen::Vector3d(0.11, 0.2, 0.28)).norm(), 1e-12);
  EXPECT_NEAR(AngleBetween(out.rotation, pose.rotation), 0.2, 1e-12);
}

TEST(PoseTest, OffsetBetweenInvertsApplyOffset) {
  std::mt19937_64 rng(14);
  for (int i = 0; i < 200; ++i) {
    const Pose from = RandomPose(rng), to = RandomPose(rng);
    ExpectPoseNear(ApplyOffset(OffsetBetween(from, to), from), to, 1e-9);
  }
}

TEST(PoseTest, RemoveOffsetUndoesApplyOffset) {
  std::mt19937_64 rng(16);
  for (int i = 0; i < 200; ++i) {
    const Pose pose = RandomPose(rng);
    const Offset offset{RandomVector(rng, 0.05), RandomVector(rng, 0.4)};
    ExpectPoseNear(RemoveOffset(offset, ApplyOffset(offset, pose)), pose, 1e-9);
    ExpectPoseNear(ApplyOffset(offset, RemoveOffset(offset, pose)), pose, 1e-9);
  }
}

TEST(PoseTest, ScaleOffsetKeepsAxisAndScalesAngle) {
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    Offset offset{RandomVector(rng, 0.05), RandomVector(rng, 0.4)};
    const double s = unit(rng);
    const Offset scaled = ScaleOffset(offset, s);
    const Eigen::Vector3d r = LogSO3(ExpSO3(scaled.rotation_rad));
    EXPECT_NEAR(r.norm(), s * offset.rotation_rad.norm(), 1e-9);
    if (r.norm() > 1e-6) {
      EXPECT_GT(r.normalized().dot(offset.rotation_rad.normalized()), 1.0 - 1e-9);
    }
    EXPECT_LT((scaled.translation_m - s * offset.translation_m).norm(), 1e-15);
  }
}

TEST(PoseTest, FiniteChecks) {
  Pose p;
  EXPECT_TRUE(IsFinite(p));
  p.translation_m.x() = std::nan("");
  EXPECT_FALSE(IsFinite(p));
  Offset o;
  o.rotation_rad.z() = INFINITY;
  EXPECT_FALSE(IsFinite(o));
}

}  // namespace
}  // namespace drc::core
