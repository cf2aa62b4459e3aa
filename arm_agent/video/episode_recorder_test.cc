#include "arm_agent/video/episode_recorder.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/videoio.hpp>

#include "arm_agent/sim/camera_model.h"
#include "arm_agent/sim/renderer.h"

namespace drc::arm::video {
namespace {

TEST(EpisodeRecorderTest, WritesAWatchableVideo) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "drc_video_test";
  std::filesystem::remove_all(dir);
  const sim::PinholeCamera top = sim::TopCamera();
  TopProjector projector = [top](const Eigen::Vector3d& p) -> std::optional<cv::Point2d> {
    const auto pixel = top.ProjectWorld(p);
    if (!pixel) return std::nullopt;
    return cv::Point2d(pixel->x(), pixel->y());
  };
  absl::StatusOr<std::unique_ptr<EpisodeRecorder>> recorder =
      EpisodeRecorder::Open(dir.string(), "arm1-ep7", 10.0, projector);
  ASSERT_TRUE(recorder.ok()) << recorder.status();
  sim::SimWorld world(sim::Task::kHarvest);
  ASSERT_TRUE(world.Reset(EpisodeSetup{}).ok());
  for (int i = 0; i < 5; ++i) {
    FrameOverlay overlay;
    overlay.step = i;
    overlay.mode = "drc";
    overlay.phase = world.Status().phase;
    core::GripperAction action;
    action.pose.translation_m = Eigen::Vector3d(0.0, 0.2, 0.3);
    overlay.policy_action = action;
    overlay.correction.translation_m = Eigen::Vector3d(0.01, 0.0, 0.0);
    overlay.executed_action = action;
    overlay.executed_action->pose.translation_m.x() += 0.01;
    ASSERT_TRUE((*recorder)->AddFrame(sim::RenderCameras(world, i), overlay).ok());
  }
  EXPECT_EQ((*recorder)->frames(), 5);
  ASSERT_TRUE((*recorder)->Close().ok());
  EXPECT_EQ((*recorder)->Close().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ((*recorder)->AddFrame(CameraImages{}, FrameOverlay{}).code(),
            absl::StatusCode::kFailedPrecondition);

  cv::VideoCapture capture((dir / "arm1-ep7.avi").string());
  ASSERT_TRUE(capture.isOpened());
  int frames = 0;
  cv::Mat frame;
  while (capture.read(frame)) {
    EXPECT_EQ(frame.cols, 1280);
    EXPECT_EQ(frame.rows, 480);
    ++frames;
  }
  EXPECT_EQ(frames, 5);
  std::filesystem::remove_all(dir);
}

TEST(EpisodeRecorderTest, RejectsBadArguments) {
  const std::string dir = ::testing::TempDir();
  EXPECT_EQ(EpisodeRecorder::Open(dir, "", 10.0).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(EpisodeRecorder::Open(dir, "../x", 10.0).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(EpisodeRecorder::Open(dir, "x", 0.0).status().code(),
            absl::StatusCode::kInvalidArgument);
  auto recorder = EpisodeRecorder::Open(dir, "bad-frames", 10.0);
  ASSERT_TRUE(recorder.ok());
  CameraImages images;
  images.top = cv::Mat(480, 640, CV_8UC3);
  EXPECT_EQ((*recorder)->AddFrame(images, FrameOverlay{}).code(),
            absl::StatusCode::kInvalidArgument);
  ASSERT_TRUE((*recorder)->Close().ok());
  std::filesystem::remove(std::filesystem::path(dir) / "bad-frames.avi");
}

}  // namespace
}  // namespace drc::arm::video
