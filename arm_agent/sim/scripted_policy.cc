#include "arm_agent/sim/scripted_policy.h"

#include <algorithm>
#include <optional>

#include "arm_agent/sim/camera_model.h"

namespace drc::arm::sim {
namespace {

using perception::FeatureIndex;
using Phase = ScriptedEpisodeState::Phase;

constexpr double kArriveM = 0.003;
constexpr double kArriveFineM = 0.002;
constexpr double kStableM = 0.002;
constexpr double kPreGraspStandoffM = 0.035;
constexpr double kLiftM = 0.025;
constexpr double kRetreatM = 0.06;
constexpr double kAboveBoxM = 0.05;
constexpr double kHoldingOpening = 0.3;
constexpr double kLostOpening = 0.15;
constexpr double kWipeStandoffM = 0.02;
constexpr double kWipePressM = 0.004;
constexpr double kWipeBackOffM = 0.03;

Eigen::Vector2d PixelOf(const core::Observation& observation, int u_index, int v_index, int width,
                        int height) {
  const double half_width = 0.5 * width;
  return Eigen::Vector2d(observation.image_features[u_index] * half_width + 0.5 * (width - 1),
                         observation.image_features[v_index] * half_width + 0.5 * (height - 1));
}

// The object seen by the wrist camera, placed with the measured pose: at the mirrors' depth
// when both mirrors see it, else where the wrist ray meets the plane y = fallback_plane_y_m.
std::optional<Eigen::Vector3d> WristEstimate(const core::Observation& observation,
                                             double fallback_plane_y_m) {
  const auto& f = observation.image_features;
  if (f[FeatureIndex::kWristVisible] < 0.5f) return std::nullopt;
  const PinholeCamera camera = WristCamera(observation.gripper_pose);
  const Eigen::Vector2d pixel = PixelOf(observation, FeatureIndex::kWristU, FeatureIndex::kWristV,
                                        camera.width, camera.height);
  const double depth = f[FeatureIndex::kMirrorDepth];
  if (depth > 0.0) {
    const Eigen::Vector3d in_camera((pixel.x() - camera.cx) * depth / camera.fx,
                                    (pixel.y() - camera.cy) * depth / camera.fy, depth);
    return camera.ToWorld(in_camera);
  }
  const Eigen::Vector3d ray = camera.RayWorld(pixel);
  if (ray.y() <= 1e-6) return std::nullopt;
  const double t = (fallback_plane_y_m - camera.position_m().y()) / ray.y();
  if (t <= 0.0) return std::nullopt;
  return camera.position_m() + t * ray;
}

// The object seen by the top camera, where its ray meets the plane z = plane_z_m.
std::optional<Eigen::Vector3d> TopEstimate(const core::Observation& observation, double plane_z_m) {
  if (observation.image_features[FeatureIndex::kTopVisible] < 0.5f) return std::nullopt;
  const PinholeCamera camera = TopCamera();
  const Eigen::Vector2d pixel =
      PixelOf(observation, FeatureIndex::kTopU, FeatureIndex::kTopV, camera.width, camera.height);
  const Eigen::Vector3d ray = camera.RayWorld(pixel);
  if (ray.z() >= -1e-6) return std::nullopt;
  const double t = (plane_z_m - camera.position_m().z()) / ray.z();
  return camera.position_m() + t * ray;
}

bool Arrived(const core::Observation& observation, const Eigen::Vector3d& goal, double tolerance) {
  return (observation.gripper_pose.translation_m - goal).norm() <= tolerance;
}

}  // namespace

ScriptedPolicy::ScriptedPolicy(const ScriptedPolicyConfig& config) : config_(config) {
  spec_.model = "scripted";
  spec_.image_feature_count = perception::kFeatureCount;
  spec_.prediction_horizon = config.prediction_horizon;
  spec_.action_dim = 7;
}

std::unique_ptr<policy::PolicyEpisodeState> ScriptedPolicy::NewEpisode(uint64_t /*seed*/) const {
  return std::make_unique<ScriptedEpisodeState>();
}

absl::StatusOr<core::ActionChunk> ScriptedPolicy::Infer(const core::Observation& observation,
                                                        policy::PolicyEpisodeState& state) const {
  if (observation.feature_count < perception::kFeatureCount) {
    return absl::InvalidArgumentError("scripted policy needs the perception feature layout");
  }
  auto* episode = dynamic_cast<ScriptedEpisodeState*>(&state);
  if (episode == nullptr) return absl::InvalidArgumentError("not a scripted episode state");
  if (spec_.prediction_horizon <= 0 || spec_.prediction_horizon > core::kMaxPredictionHorizon) {
    return absl::InvalidArgumentError("prediction horizon out of range");
  }
  const Target target = config_.task == Task::kHarvest ? InferHarvest(observation, *episode)
                                                       : InferWipe(observation, *episode);
  core::ActionChunk chunk;
  chunk.length = spec_.prediction_horizon;
  const Eigen::Vector3d start = observation.gripper_pose.translation_m;
  const Eigen::Vector3d to_go = target.position_m - start;
  const double distance = to_go.norm();
  const double step = config_.speed_m_s * config_.period_s;
  for (int k = 0; k < chunk.length; ++k) {
    core::GripperAction& action = chunk.actions[k];
    const double travelled = std::min(distance, (k + 1) * step);
    action.pose.translation_m = distance > 0.0 ? start + to_go * (travelled / distance) : start;
    action.pose.rotation = Eigen::Quaterniond::Identity();
    action.gripper_opening = target.gripper_opening;
  }
  return chunk;
}

ScriptedPolicy::Target ScriptedPolicy::InferHarvest(const core::Observation& observation,
                                                    ScriptedEpisodeState& state) const {
  const HarvestParams& h = config_.layout.harvest;
  const Eigen::Vector3d here = observation.gripper_pose.translation_m;
  const Eigen::Vector3d standoff(0.0, kPreGraspStandoffM, 0.0);
  // The nominal fruit height: below the rope's lowest point by the hook and a raspberry's radius.
  const double nominal_z = h.rope_anchor_z_m - h.rope_sag_m - h.hook_length_m - 0.008;
  const auto locate = [&]() -> std::optional<Eigen::Vector3d> {
    if (auto wrist = WristEstimate(observation, h.rope_y_m)) return wrist;
    return TopEstimate(observation, nominal_z);
  };
  switch (state.phase) {
    case Phase::kLocate: {
      const std::optional<Eigen::Vector3d> estimate = locate();
      if (!estimate) return {here, 1.0};
      state.object_m = *estimate;
      state.goal_m = *estimate - standoff;
      state.phase = Phase::kAlign;
      return {state.goal_m, 1.0};
    }
    case Phase::kAlign: {
      if (!Arrived(observation, state.goal_m, kArriveM)) return {state.goal_m, 1.0};
      const std::optional<Eigen::Vector3d> estimate = WristEstimate(observation, h.rope_y_m);
      if (!estimate) {
        state.phase = Phase::kLocate;
        return {here, 1.0};
      }
      if ((*estimate - state.object_m).norm() <= kStableM) {
        state.phase = Phase::kReach;
        state.goal_m = *estimate;
      } else {
        state.goal_m = *estimate - standoff;
      }
      state.object_m = *estimate;
      return {state.goal_m, 1.0};
    }
    case Phase::kReach:
      if (Arrived(observation, state.goal_m, kArriveFineM)) {
        state.phase = Phase::kClose;
        state.waits = 0;
        return {state.goal_m, 0.0};
      }
      return {state.goal_m, 1.0};
    case Phase::kClose:
      // Give the jaws a full chunk to close before judging.
      if (state.waits++ < 1) return {state.goal_m, 0.0};
      if (observation.gripper_opening > kHoldingOpening) {
        state.phase = Phase::kLift;
        state.goal_m = here + Eigen::Vector3d(0.0, 0.0, kLiftM);
        return {state.goal_m, 0.0};
      }
      state.phase = Phase::kBackOff;
      state.goal_m = here - standoff;
      return {state.goal_m, 1.0};
    case Phase::kLift:
    case Phase::kRetreat:
    case Phase::kPlace: {
      if (observation.gripper_opening < kLostOpening) {
        state.phase = Phase::kBackOff;
        state.goal_m = here - standoff;
        return {state.goal_m, 1.0};
      }
      if (!Arrived(observation, state.goal_m, kArriveM)) return {state.goal_m, 0.0};
      if (state.phase == Phase::kLift) {
        state.phase = Phase::kRetreat;
        state.goal_m = here - Eigen::Vector3d(0.0, kRetreatM, 0.0);
      } else if (state.phase == Phase::kRetreat) {
        state.phase = Phase::kPlace;
        state.goal_m = Eigen::Vector3d(h.box_center_xy_m.x(), h.box_center_xy_m.y(),
                                       h.box_base_z_m + h.box_height_m + kAboveBoxM);
      } else {
        state.phase = Phase::kRelease;
        return {state.goal_m, 1.0};
      }
      return {state.goal_m, 0.0};
    }
    case Phase::kRelease:
      state.phase = Phase::kDone;
      return {state.goal_m, 1.0};
    case Phase::kBackOff:
      if (Arrived(observation, state.goal_m, kArriveM)) state.phase = Phase::kLocate;
      return {state.goal_m, 1.0};
    case Phase::kPress:
    case Phase::kStroke:
    case Phase::kDone:
      break;
  }
  return {state.goal_m, 1.0};
}

ScriptedPolicy::Target ScriptedPolicy::InferWipe(const core::Observation& observation,
                                                 ScriptedEpisodeState& state) const {
  const WipeParams& w = config_.layout.wipe;
  const Eigen::Vector3d here = observation.gripper_pose.translation_m;
  // Stroke from below the largest possible stain to above it, cloth included.
  const double margin = 0.5 * w.stain_max_diameter_m + 0.5 * w.patch_height_m;
  const auto align_goal = [&](const Eigen::Vector3d& stain) {
    return Eigen::Vector3d(stain.x(), stain.y() - kWipeStandoffM, stain.z() - margin);
  };
  switch (state.phase) {
    case Phase::kLocate: {
      const std::optional<Eigen::Vector3d> estimate = WristEstimate(observation, w.board_y_m);
      if (!estimate) {
        // Nothing salient in view: after a stroke that means the board is clean.
        if (state.have_estimate) state.phase = Phase::kDone;
        return {here, 0.0};
      }
      state.have_estimate = true;
      state.object_m = *estimate;
      state.goal_m = align_goal(*estimate);
      state.phase = Phase::kAlign;
      return {state.goal_m, 0.0};
    }
    case Phase::kAlign: {
      if (!Arrived(observation, state.goal_m, kArriveM)) return {state.goal_m, 0.0};
      const std::optional<Eigen::Vector3d> estimate = WristEstimate(observation, w.board_y_m);
      if (!estimate) {
        state.phase = Phase::kLocate;
        return {here, 0.0};
      }
      const bool stable = (*estimate - state.object_m).norm() <= kStableM;
      state.object_m = *estimate;
      if (!stable) {
        state.goal_m = align_goal(*estimate);
        return {state.goal_m, 0.0};
      }
      state.phase = Phase::kPress;
      state.goal_m =
          Eigen::Vector3d(estimate->x(), estimate->y() + kWipePressM, estimate->z() - margin);
      return {state.goal_m, 0.0};
    }
    case Phase::kPress:
      if (Arrived(observation, state.goal_m, kArriveFineM)) {
        state.phase = Phase::kStroke;
        state.goal_m.z() = state.object_m.z() + margin;
      }
      return {state.goal_m, 0.0};
    case Phase::kStroke:
      if (Arrived(observation, state.goal_m, kArriveM)) {
        // Check from below, where the stain was seen before: from the top of the stroke the
        // gripper itself hides the board below it.
        state.phase = Phase::kBackOff;
        state.goal_m = Eigen::Vector3d(here.x(), state.object_m.y() - kWipeBackOffM,
                                       state.object_m.z() - margin);
      }
      return {state.goal_m, 0.0};
    case Phase::kBackOff:
      if (Arrived(observation, state.goal_m, kArriveM)) state.phase = Phase::kLocate;
      return {state.goal_m, 0.0};
    default:
      break;
  }
  return {state.phase == Phase::kDone ? here : state.goal_m, 0.0};
}

}  // namespace drc::arm::sim
