#ifndef DRC_ARM_AGENT_SIM_SIM_WORLD_H_
#define DRC_ARM_AGENT_SIM_SIM_WORLD_H_

// The simulated world of one arm: the arm model, the gripper, and the task scene (harvest or
// wipe) with its scoring rules. Everything follows docs/simulation.md. Deterministic: the same
// task, parameters, setup and sequence of Step() calls give bit-identical results.
//
// Thread-safety: not safe for concurrent use (the backend drives it from one thread).

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "arm_agent/backend.h"
#include "arm_agent/sim/arm_model.h"
#include "arm_agent/sim/sim_params.h"
#include "core/pose.h"

namespace drc::arm::sim {

enum class GraspResult {
  kNoContact,  // the jaws closed without meeting the fruit
  kCaptured,
  kSlipped,  // the jaws met the fruit but pushed or squeezed it out
};

// The grasp rule of docs/simulation.md. `fruit_in_gripper_m` is the fruit centre minus the TCP
// in the gripper frame; `open_aperture_m` the jaw aperture when closing began.
GraspResult EvaluateGrasp(const GripperParams& gripper, double fruit_radius_m,
                          const Eigen::Vector3d& fruit_in_gripper_m, double open_aperture_m);

// Where the fruit is in the harvest task.
enum class FruitState { kHanging, kGraspedHooked, kCarried, kInBox, kDropped };

// The wipe task's stain as a grid of cells in the board plane (x, z).
struct Stain {
  Eigen::Vector2d center_xz_m = Eigen::Vector2d::Zero();
  double diameter_m = 0.0;
  double cell_m = 0.0005;
  // Centre of cell (0, 0); cell (row, col) is at origin + (col, row) * cell_m (row grows with z).
  Eigen::Vector2d origin_xz_m = Eigen::Vector2d::Zero();
  int side_cells = 0;
  // 1 where ink remains, 0 where erased or outside the circle; row-major.
  std::vector<uint8_t> ink;
  int total_cells = 0;
  int remaining_cells = 0;

  double ErasedFraction() const {
    return total_cells == 0 ? 0.0 : 1.0 - static_cast<double>(remaining_cells) / total_cells;
  }
};

class SimWorld {
 public:
  explicit SimWorld(Task task, const SimParams& params = SimParams{});

  // Builds the episode's scene from setup.seed. Errors: NOT_FOUND for an unknown object
  // (harvest: raspberry, orange_tomato, green_tomato or ""; wipe: stain or ""),
  // INVALID_ARGUMENT for a non-positive time limit.
  absl::Status Reset(const EpisodeSetup& setup);

  // Advances simulated time by period_s (in internal steps of params.arm.internal_step_s)
  // while commanding `target`. The arm keeps moving after the episode is done; the task's
  // state and score are frozen then.
  void Step(const core::GripperAction& target, double period_s);

  Task task() const { return task_; }
  const SimParams& params() const { return params_; }
  uint64_t seed() const { return seed_; }
  double time_s() const { return static_cast<double>(steps_) * params_.arm.internal_step_s; }
  int64_t stamp_ns() const;

  // What the robot measures: motor-side pose and the jaw opening (0..1).
  const core::Pose& measured_pose() const { return arm_.motor_pose(); }
  double measured_opening() const { return aperture_m_ / params_.gripper.max_aperture_m; }
  core::Pose actual_pose() const { return arm_.actual_pose(); }
  Eigen::Vector3d free_position() const { return arm_.free_position(); }
  double aperture_m() const { return aperture_m_; }

  // Harvest scene.
  const FruitSpec& fruit() const { return fruit_; }
  double fruit_radius_m() const { return 0.5 * fruit_.diameter_m; }
  const Eigen::Vector3d& fruit_center_m() const { return fruit_center_m_; }
  // The bottom of the hook's curl (on the rope while hanging).
  Eigen::Vector3d hook_curl_m() const;
  FruitState fruit_state() const { return fruit_state_; }
  // The fruit's centre in the actual gripper frame (x across the jaws, y along the fingers).
  Eigen::Vector3d FruitInGripper() const;
  // The jaw opening at which a grasp is judged and a fruit is held (a fruit wider than the
  // jaws' stroke is foam, held squeezed 1 mm per side).
  double HeldAperture() const;
  double RopeZ(double x_m) const;
  // Fruit centre height when hanging at x.
  double HangingZ(double x_m) const;
  int failed_grasps() const { return failed_grasps_; }

  // Wipe scene.
  const Stain& stain() const { return stain_; }
  bool in_contact() const { return in_contact_; }

  TaskStatus Status() const;
  SimGroundTruth GroundTruth() const;

 private:
  struct Guidance {
    std::string phase;
    double progress = 0.0;
    core::Pose desired;
    double task_error_m = 0.0;
    bool failing = false;
  };

  void SubStep(const core::GripperAction& target, double dt_s);
  void StepGripper(double commanded_opening, double dt_s);
  void StepHarvest();
  // Keeps the episode's first harvest failure event: what follows it (a torn-off fruit grasped
  // at again and missed) is its consequence, not its cause.
  void NoteFailure(const char* cause);
  void StepWipe();
  void Finish(double score, const std::string& outcome);
  // Where the actual TCP would be with the motor at the commanded target (the static error
  // taken as it is now): where the arm is heading.
  Eigen::Vector3d Heading() const;
  Guidance HarvestGuidance() const;
  Guidance WipeGuidance() const;
  // The ideal expert's next wipe stroke over the remaining ink (there must be some).
  struct WipeStroke {
    double x_m = 0.0;         // the stroke's x (the cloth's centre)
    double bottom_z_m = 0.0;  // the lowest and highest remaining ink cells within its band
    double top_z_m = 0.0;
  };
  WipeStroke NextWipeStroke() const;
  // Whether any ink remains within half_width_m of x_m (at any height).
  bool InkWithin(double x_m, double half_width_m) const;

  Task task_;
  SimParams params_;
  ArmModel arm_;
  uint64_t seed_ = 0;
  double time_limit_s_ = 60.0;
  int64_t steps_ = 0;

  double aperture_m_ = 0.0;
  double previous_aperture_m_ = 0.0;
  double close_start_aperture_m_ = 0.0;
  bool closing_ = false;

  FruitSpec fruit_ = kFruits[0];
  Eigen::Vector3d fruit_center_m_ = Eigen::Vector3d::Zero();
  FruitState fruit_state_ = FruitState::kHanging;
  // Fruit centre relative to the TCP in the gripper frame while held.
  Eigen::Vector3d grip_offset_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d hang_point_m_ = Eigen::Vector3d::Zero();
  int failed_grasps_ = 0;

  Stain stain_;
  bool in_contact_ = false;

  bool done_ = false;
  double score_ = 0.0;
  std::string outcome_;
  // The last failure event (TaskStatus::failure); cleared by a success.
  std::string failure_;
  // The last commanded target, and how long the cloth has been meant to press without contact.
  core::GripperAction commanded_;
  double pressing_without_contact_s_ = 0.0;
  // Wipe: how long since a stain cell was last erased (or since the start), and how long the
  // cloth has pressed with no ink left in its band.
  double since_erased_s_ = 0.0;
  double pressing_clean_s_ = 0.0;
};

}  // namespace drc::arm::sim

#endif  // DRC_ARM_AGENT_SIM_SIM_WORLD_H_
