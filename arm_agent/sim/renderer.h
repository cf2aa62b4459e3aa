#ifndef DRC_ARM_AGENT_SIM_RENDERER_H_
#define DRC_ARM_AGENT_SIM_RENDERER_H_

// Renders the simulated world's top and wrist camera images (320x240 BGR) with OpenCV from the
// pinhole models of camera_model.h: painter's algorithm over shaded primitives, the fruit as a
// shaded circle of its true projected size, the stain through the board plane's homography, the
// mirror strips from their virtual cameras, then seeded Gaussian sensor noise (rounded N(0, sigma)
// per pixel and channel, read from a precomputed table at positions drawn from the seed).
//
// Thread-safety: Render() is const and safe to call concurrently on distinct worlds.

#include <cstdint>
#include <opencv2/core/mat.hpp>

#include "arm_agent/backend.h"
#include "arm_agent/sim/camera_model.h"
#include "arm_agent/sim/sim_world.h"

namespace drc::arm::sim {

struct RenderOptions {
  // Sensor noise per channel, grey levels; 0 renders without noise.
  double noise_sigma = 2.0;
  perception::MirrorGeometry mirrors = SimMirrors();
};

// Renders one view of `world` through `camera` into `image` (resized to the camera's size).
// `wrist_view` selects the wall background (else the floor).
void RenderView(const SimWorld& world, const PinholeCamera& camera, bool wrist_view,
                cv::Mat& image);

// Both cameras at the world's current state. `frame_index` seeds the noise together with the
// world's episode seed, so a frame is reproducible.
CameraImages RenderCameras(const SimWorld& world, uint64_t frame_index,
                           const RenderOptions& options = RenderOptions{});

}  // namespace drc::arm::sim

#endif  // DRC_ARM_AGENT_SIM_RENDERER_H_
