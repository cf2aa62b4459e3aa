#include "arm_agent/sim/renderer.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "arm_agent/perception/features.h"
#include "arm_agent/sim/test_steering.h"

namespace drc::arm::sim {
namespace {

EpisodeSetup MakeSetup(uint64_t seed, const std::string& object = "") {
  EpisodeSetup setup;
  setup.seed = seed;
  setup.object = object;
  return setup;
}

perception::Blob BlobIn(const cv::Mat& image, const cv::Rect& region) {
  return perception::FindSalientBlob(image, region, perception::PerceptionConfig{});
}

TEST(RendererTest, TopViewPutsTheFruitWhereThePinholeModelSays) {
  for (uint64_t seed = 0; seed < 10; ++seed) {
    for (const FruitSpec& fruit : kFruits) {
      SimWorld world(Task::kHarvest);
      ASSERT_TRUE(world.Reset(MakeSetup(seed, std::string(fruit.name))).ok());
      const CameraImages images = RenderCameras(world, 0);
      ASSERT_EQ(images.top.cols, 320);
      ASSERT_EQ(images.top.rows, 240);
      ASSERT_EQ(images.top.type(), CV_8UC3);
      const PinholeCamera camera = TopCamera();
      const Eigen::Vector2d expected = *camera.ProjectWorld(world.fruit_center_m());
      const perception::Blob blob = BlobIn(images.top, cv::Rect(0, 0, 320, 240));
      ASSERT_TRUE(blob.visible) << fruit.name << " seed " << seed;
      EXPECT_NEAR(blob.u_px, expected.x(), 1.0) << fruit.name << " seed " << seed;
      // The rope passes over the fruit's far edge as seen from above, hiding up to ~2 rows.
      EXPECT_NEAR(blob.v_px, expected.y(), 2.0) << fruit.name << " seed " << seed;
      const double depth = camera.ToCamera(world.fruit_center_m()).z();
      const double diameter_px = camera.fx * fruit.diameter_m / depth;
      EXPECT_NEAR(2.0 * std::sqrt(blob.area_px / M_PI), diameter_px, 2.0);
    }
  }
}

TEST(RendererTest, WristViewPutsTheFruitWhereThePinholeModelSays) {
  SimWorld world(Task::kHarvest);
  ASSERT_TRUE(world.Reset(MakeSetup(11)).ok());
  testing::SteerActualTo(world, world.fruit_center_m() + Eigen::Vector3d(0.004, -0.04, 0.003), 1.0);
  const CameraImages images = RenderCameras(world, 3);
  const PinholeCamera camera = WristCamera(world.actual_pose());
  const Eigen::Vector2d expected = *camera.ProjectWorld(world.fruit_center_m());
  const perception::Blob blob = BlobIn(images.wrist, cv::Rect(64, 0, 192, 240));
  ASSERT_TRUE(blob.visible);
  EXPECT_NEAR(blob.u_px, expected.x(), 1.5);
  EXPECT_NEAR(blob.v_px, expected.y(), 1.5);
  const double depth = camera.ToCamera(world.fruit_center_m()).z();
  EXPECT_NEAR(2.0 * std::sqrt(blob.area_px / M_PI), camera.fx * world.fruit().diameter_m / depth,
              2.0);
}

TEST(RendererTest, StainIsDrawnOnTheBoardWhereThePinholeModelSays) {
  SimWorld world(Task::kWipe);
  ASSERT_TRUE(world.Reset(MakeSetup(5)).ok());
  const CameraImages images = RenderCameras(world, 0);
  const PinholeCamera camera = WristCamera(world.actual_pose());
  const Eigen::Vector3d stain(world.stain().center_xz_m.x(), world.params().wipe.board_y_m,
                              world.stain().center_xz_m.y());
  const Eigen::Vector2d expected = *camera.ProjectWorld(stain);
  const perception::Blob blob = BlobIn(images.wrist, cv::Rect(64, 0, 192, 240));
  ASSERT_TRUE(blob.visible);
  // A circle on a tilted plane projects to an ellipse whose centroid is within a pixel of the
  // centre's projection at this size.
  EXPECT_NEAR(blob.u_px, expected.x(), 1.5);
  EXPECT_NEAR(blob.v_px, expected.y(), 1.5);
}

TEST(RendererTest, SameSeedAndFrameRenderTheSameImages) {
  SimWorld a(Task::kHarvest);
  SimWorld b(Task::kHarvest);
  ASSERT_TRUE(a.Reset(MakeSetup(9)).ok());
  ASSERT_TRUE(b.Reset(MakeSetup(9)).ok());
  const CameraImages first = RenderCameras(a, 4);
  const CameraImages second = RenderCameras(b, 4);
  const CameraImages other_frame = RenderCameras(b, 5);
  EXPECT_EQ(cv::norm(first.top, second.top, cv::NORM_L1), 0.0);
  EXPECT_EQ(cv::norm(first.wrist, second.wrist, cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(first.top, other_frame.top, cv::NORM_L1), 0.0);
}

TEST(RendererTest, FixturesAreNotSalient) {
  // Everything but the object is neutral, so the salient pixels are the object's alone.
  SimWorld world(Task::kHarvest);
  ASSERT_TRUE(world.Reset(MakeSetup(2)).ok());
  const CameraImages images = RenderCameras(world, 0);
  const perception::Blob blob = BlobIn(images.top, cv::Rect(0, 0, 320, 240));
  ASSERT_TRUE(blob.visible);
  EXPECT_NEAR(blob.salient_fraction * 320 * 240, blob.area_px, 0.5);
}

}  // namespace
}  // namespace drc::arm::sim
