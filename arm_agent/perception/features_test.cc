#include "arm_agent/perception/features.h"

#include <gtest/gtest.h>

#include <cmath>

#include "arm_agent/sim/camera_model.h"
#include "arm_agent/sim/renderer.h"
#include "arm_agent/sim/sim_world.h"
#include "arm_agent/sim/test_steering.h"

namespace drc::arm::perception {
namespace {

// Error bounds promised for rendered 320x240 frames with sigma = 2 noise (docs: features.h):
constexpr double kCentroidBoundPx = 1.0;
// From above the rope crosses the fruit's far edge and hides up to two rows of it.
constexpr double kTopCentroidBoundPx = 2.0;
constexpr double kTopDiameterBoundPx = 2.0;
constexpr double kDiameterBoundPx = 1.5;
constexpr double kMirrorDepthBoundM = 0.003;

double ToPxU(float u) { return u * 160.0 + 159.5; }
double ToPxV(float v) { return v * 160.0 + 119.5; }

PerceptionConfig SimConfig() {
  PerceptionConfig config;
  config.mirrors = sim::SimMirrors();
  return config;
}

TEST(FeaturesTest, AllThreeFruitsAreSeenWithinTheBound) {
  for (const sim::FruitSpec& fruit : sim::kFruits) {
    for (uint64_t seed = 100; seed < 108; ++seed) {
      sim::SimWorld world(sim::Task::kHarvest);
      EpisodeSetup setup;
      setup.seed = seed;
      setup.object = std::string(fruit.name);
      ASSERT_TRUE(world.Reset(setup).ok());
      // Pre-grasp: 35 mm in front of the fruit with a few millimetres of misalignment.
      sim::testing::SteerActualTo(
          world, world.fruit_center_m() + Eigen::Vector3d(0.003, -0.035, -0.002), 1.0);
      const CameraImages images = sim::RenderCameras(world, seed);
      absl::StatusOr<FeatureVector> features = ExtractFeatures(images, SimConfig());
      ASSERT_TRUE(features.ok());
      const FeatureVector& f = *features;
      const std::string label = std::string(fruit.name) + " seed " + std::to_string(seed);

      const sim::PinholeCamera top = sim::TopCamera();
      const Eigen::Vector2d top_px = *top.ProjectWorld(world.fruit_center_m());
      ASSERT_EQ(f[kTopVisible], 1.0f) << label;
      // The gripper may hide part of the fruit from above; the bound holds for what is seen.
      EXPECT_NEAR(ToPxU(f[kTopU]), top_px.x(), kTopCentroidBoundPx) << label;
      EXPECT_NEAR(ToPxV(f[kTopV]), top_px.y(), kTopCentroidBoundPx) << label;

      const sim::PinholeCamera wrist = sim::WristCamera(world.actual_pose());
      const Eigen::Vector3d in_camera = wrist.ToCamera(world.fruit_center_m());
      const Eigen::Vector2d wrist_px = wrist.Project(in_camera);
      ASSERT_EQ(f[kWristVisible], 1.0f) << label;
      EXPECT_NEAR(ToPxU(f[kWristU]), wrist_px.x(), kCentroidBoundPx) << label;
      EXPECT_NEAR(ToPxV(f[kWristV]), wrist_px.y(), kCentroidBoundPx) << label;
      EXPECT_NEAR(f[kWristDiameter] * 320.0, wrist.fx * fruit.diameter_m / in_camera.z(),
                  kDiameterBoundPx)
          << label;
      EXPECT_NEAR(f[kWristFill], M_PI / 4.0, 0.1) << label;

      ASSERT_EQ(f[kMirrorLeftVisible], 1.0f) << label;
      ASSERT_EQ(f[kMirrorRightVisible], 1.0f) << label;
      EXPECT_NEAR(f[kMirrorDepth], in_camera.z(), kMirrorDepthBoundM) << label;
      EXPECT_NEAR(f[kMirrorLateral], in_camera.x(), kMirrorDepthBoundM) << label;
    }
  }
}

TEST(FeaturesTest, TopViewDiameterMatchesTheProjectedSize) {
  for (const sim::FruitSpec& fruit : sim::kFruits) {
    sim::SimWorld world(sim::Task::kHarvest);
    EpisodeSetup setup;
    setup.seed = 3;
    setup.object = std::string(fruit.name);
    ASSERT_TRUE(world.Reset(setup).ok());
    const CameraImages images = sim::RenderCameras(world, 0);
    const FeatureVector f = *ExtractFeatures(images, SimConfig());
    const sim::PinholeCamera top = sim::TopCamera();
    const double depth = top.ToCamera(world.fruit_center_m()).z();
    EXPECT_NEAR(f[kTopDiameter] * 320.0, top.fx * fruit.diameter_m / depth, kTopDiameterBoundPx);
  }
}

TEST(FeaturesTest, StainIsSeenAndShrinksAsItIsWiped) {
  sim::SimWorld world(sim::Task::kWipe);
  EpisodeSetup setup;
  setup.seed = 4;
  ASSERT_TRUE(world.Reset(setup).ok());
  const Eigen::Vector2d stain = world.stain().center_xz_m;
  const double board_y = world.params().wipe.board_y_m;
  sim::testing::SteerActualTo(
      world, Eigen::Vector3d(stain.x(), board_y - 0.02, stain.y() - 0.5 * world.stain().diameter_m),
      0.0);
  const FeatureVector before = *ExtractFeatures(sim::RenderCameras(world, 0), SimConfig());
  ASSERT_EQ(before[kWristVisible], 1.0f);
  const sim::PinholeCamera wrist = sim::WristCamera(world.actual_pose());
  const Eigen::Vector3d in_camera = wrist.ToCamera(Eigen::Vector3d(stain.x(), board_y, stain.y()));
  EXPECT_NEAR(ToPxU(before[kWristU]), wrist.Project(in_camera).x(), kCentroidBoundPx);
  ASSERT_GT(before[kMirrorDepth], 0.0f);
  EXPECT_NEAR(before[kMirrorDepth], in_camera.z(), kMirrorDepthBoundM);
  // One pressed stroke up the middle.
  core::GripperAction press;
  press.pose.translation_m = world.measured_pose().translation_m + Eigen::Vector3d(0, 0.025, 0);
  world.Step(press, 1.0);
  press.pose.translation_m.z() += world.stain().diameter_m + 0.02;
  world.Step(press, 2.0);
  press.pose.translation_m.y() -= 0.045;
  press.pose.translation_m.z() -= world.stain().diameter_m + 0.02;
  world.Step(press, 2.0);
  ASSERT_GT(world.stain().ErasedFraction(), 0.3);
  const FeatureVector after = *ExtractFeatures(sim::RenderCameras(world, 1), SimConfig());
  EXPECT_LT(after[kWristSalientFraction], before[kWristSalientFraction]);
}

TEST(FeaturesTest, NeutralImagesShowNothing) {
  CameraImages images;
  images.top = cv::Mat(240, 320, CV_8UC3, cv::Scalar(120, 122, 118));
  images.wrist = cv::Mat(240, 320, CV_8UC3, cv::Scalar(230, 230, 228));
  const FeatureVector f = *ExtractFeatures(images, PerceptionConfig{});
  for (float value : f) EXPECT_EQ(value, 0.0f);
}

TEST(FeaturesTest, RejectsBadImages) {
  CameraImages images;
  images.top = cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(0));
  EXPECT_EQ(ExtractFeatures(images, PerceptionConfig{}).status().code(),
            absl::StatusCode::kInvalidArgument);
  images.wrist = cv::Mat(240, 320, CV_8UC1, cv::Scalar::all(0));
  EXPECT_EQ(ExtractFeatures(images, PerceptionConfig{}).status().code(),
            absl::StatusCode::kInvalidArgument);
  images.wrist = cv::Mat(240, 100, CV_8UC3, cv::Scalar::all(0));
  EXPECT_EQ(ExtractFeatures(images, PerceptionConfig{}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(FeaturesTest, ObservationCarriesFeaturesAndProprioception) {
  sim::SimWorld world(sim::Task::kHarvest);
  ASSERT_TRUE(world.Reset(EpisodeSetup{}).ok());
  const CameraImages images = sim::RenderCameras(world, 0);
  BackendState state;
  state.stamp_ns = 123;
  state.measured_pose.translation_m = Eigen::Vector3d(0.1, 0.2, 0.3);
  state.gripper_opening = 0.4;
  absl::StatusOr<core::Observation> observation = BuildObservation(images, state, SimConfig());
  ASSERT_TRUE(observation.ok());
  EXPECT_EQ(observation->stamp_ns, 123);
  EXPECT_EQ(observation->feature_count, kFeatureCount);
  EXPECT_EQ(observation->gripper_pose.translation_m, state.measured_pose.translation_m);
  EXPECT_EQ(observation->gripper_opening, 0.4);
  EXPECT_EQ(observation->image_features[kTopVisible], 1.0f);
}

}  // namespace
}  // namespace drc::arm::perception
