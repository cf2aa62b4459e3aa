#ifndef DRC_ARM_AGENT_SIM_SCRIPTED_POLICY_H_
#define DRC_ARM_AGENT_SIM_SCRIPTED_POLICY_H_

// "scripted": a hand-written, SIM-ONLY controller for the harvest and wipe tasks. It is not a
// learned policy and must never be reported as a learning result; it exists so the platform
// (control loop, corrections, recording, video) can run end to end before a trained policy
// exists, and as a floor to compare learned policies against.
//
// It sees what a learned policy sees: the observation's image features (perception's layout)
// and the MEASURED gripper pose. It turns features into a 3-D object estimate with the sim's
// camera calibration (camera_model.h) and the measured pose, so perception error, backlash and
// rail deflection all reach it. It knows the scene's nominal layout (rope line, board plane, box
// position, the largest stain size), as a controller written for one workcell would.
//
// Rules (fixed once from the task's geometry, not adjusted to a success rate):
//  harvest: locate (wrist view with mirror depth; else the wrist ray meets the rope's plane;
//    else the top-view ray meets the nominal fruit height) -> go to a pre-grasp 35 mm in front
//    -> re-look until two successive estimates agree within 2 mm -> reach the estimate -> close
//    -> if the jaws stopped open (> 0.3), something is held: lift 25 mm, retreat 60 mm, go above
//    the box, open; if they closed fully, open and locate again.
//  wipe: locate the largest stain blob (mirror depth when both mirrors see it, else the wrist ray
//    meets the nominal board plane) -> align 20 mm in front of the board, below the blob by half
//    the largest stain (17.5 mm) plus half the cloth -> re-look once aligned -> press 4 mm past
//    the estimated board -> stroke up past the blob's top by the same margin -> back off 30 mm
//    and down to the stroke's start, where the stain was seen from, and look again (check,
//    repeat) until no stain is seen.
// Every chunk moves from the measured pose towards the phase's target at 0.10 m/s.
//
// Thread-safety: Infer is const and reentrant; each episode has its own ScriptedEpisodeState.

#include <Eigen/Core>
#include <memory>
#include <string>

#include "arm_agent/perception/features.h"
#include "arm_agent/sim/sim_params.h"
#include "policy_service/policy.h"

namespace drc::arm::sim {

struct ScriptedPolicyConfig {
  Task task = Task::kHarvest;
  // The scene layout the controller was written for (nominal, not the episode's truth).
  SimParams layout;
  perception::MirrorGeometry mirrors;
  int prediction_horizon = 16;
  double speed_m_s = 0.10;
  double period_s = 0.1;
};

class ScriptedEpisodeState;

class ScriptedPolicy : public policy::Policy {
 public:
  explicit ScriptedPolicy(const ScriptedPolicyConfig& config);

  const policy::PolicySpec& spec() const override { return spec_; }
  const std::string& version() const override { return version_; }
  std::unique_ptr<policy::PolicyEpisodeState> NewEpisode(uint64_t seed) const override;
  // INVALID_ARGUMENT when the observation carries fewer than perception::kFeatureCount features
  // or the state is not one of this policy's.
  absl::StatusOr<core::ActionChunk> Infer(const core::Observation& observation,
                                          policy::PolicyEpisodeState& state) const override;

 private:
  struct Target {
    Eigen::Vector3d position_m;
    double gripper_opening;
  };

  Target InferHarvest(const core::Observation& observation, ScriptedEpisodeState& state) const;
  Target InferWipe(const core::Observation& observation, ScriptedEpisodeState& state) const;

  ScriptedPolicyConfig config_;
  policy::PolicySpec spec_;
  std::string version_ = "scripted";
};

// Per-episode memory of the scripted controller (its phase and last estimates).
class ScriptedEpisodeState : public policy::PolicyEpisodeState {
 public:
  enum class Phase {
    kLocate,
    kAlign,
    kReach,
    kClose,
    kLift,
    kRetreat,
    kPlace,
    kRelease,
    kPress,
    kStroke,
    kBackOff,
    kDone
  };
  Phase phase = Phase::kLocate;
  Eigen::Vector3d object_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal_m = Eigen::Vector3d::Zero();
  bool have_estimate = false;
  int waits = 0;
};

}  // namespace drc::arm::sim

#endif  // DRC_ARM_AGENT_SIM_SCRIPTED_POLICY_H_
