#include "arm_agent/sim/sim_world.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "arm_agent/sim/random.h"
#include "core/status_macros.h"

namespace drc::arm::sim {
namespace {

// Sliding with the friction cone: how far the sphere's equator may lie beyond a pad's edge.
double FrictionMargin(const GripperParams& gripper, double radius_m) {
  return radius_m * std::sin(std::atan(gripper.friction));
}

core::Pose PoseAt(const Eigen::Vector3d& position) {
  core::Pose pose;
  pose.translation_m = position;
  return pose;
}

// Calls visit(cell_xz) with the board position of every cell where ink remains.
template <typename Visit>
void ForEachInkCell(const Stain& stain, Visit visit) {
  for (int row = 0; row < stain.side_cells; ++row) {
    for (int col = 0; col < stain.side_cells; ++col) {
      if (stain.ink[static_cast<size_t>(row) * stain.side_cells + col] == 0) continue;
      visit(Eigen::Vector2d(stain.origin_xz_m + stain.cell_m * Eigen::Vector2d(col, row)));
    }
  }
}

}  // namespace

GraspResult EvaluateGrasp(const GripperParams& gripper, double fruit_radius_m,
                          const Eigen::Vector3d& fruit_in_gripper_m, double open_aperture_m) {
  const double dx = fruit_in_gripper_m.x();
  const double dy = fruit_in_gripper_m.y();
  const double dz = fruit_in_gripper_m.z();
  const double half_pad = 0.5 * gripper.pad_height_m;
  const double half_length = 0.5 * gripper.finger_length_m;
  const bool near =
      std::abs(dx) < 0.5 * open_aperture_m + gripper.jaw_thickness_m + fruit_radius_m &&
      std::abs(dz) < half_pad + fruit_radius_m && std::abs(dy) < half_length + fruit_radius_m;
  if (!near) return GraspResult::kNoContact;
  const double margin = FrictionMargin(gripper, fruit_radius_m);
  const bool lateral = std::abs(dx) < 0.5 * open_aperture_m;
  const bool vertical = std::abs(dz) < half_pad + margin;
  const bool depth = dy < half_length + margin && dy > -half_length - fruit_radius_m;
  return lateral && vertical && depth ? GraspResult::kCaptured : GraspResult::kSlipped;
}

SimWorld::SimWorld(Task task, const SimParams& params)
    : task_(task), params_(params), arm_(params.arm) {
  arm_.Reset(PoseAt(params_.home_m));
}

int64_t SimWorld::stamp_ns() const { return static_cast<int64_t>(std::llround(time_s() * 1e9)); }

double SimWorld::RopeZ(double x_m) const {
  const HarvestParams& h = params_.harvest;
  const double u = std::clamp(x_m / h.rope_anchor_x_m, -1.0, 1.0);
  return h.rope_anchor_z_m - h.rope_sag_m * (1.0 - u * u);
}

double SimWorld::HangingZ(double x_m) const {
  return RopeZ(x_m) - params_.harvest.hook_length_m - fruit_radius_m();
}

Eigen::Vector3d SimWorld::hook_curl_m() const {
  return fruit_center_m_ +
         Eigen::Vector3d(0.0, 0.0, fruit_radius_m() + params_.harvest.hook_length_m);
}

absl::Status SimWorld::Reset(const EpisodeSetup& setup) {
  if (!(setup.time_limit_s > 0.0)) {
    return absl::InvalidArgumentError("time_limit_s must be positive");
  }
  if (task_ == Task::kHarvest) {
    DRC_ASSIGN_OR_RETURN(FruitSpec fruit, FindFruit(setup.object));
    fruit_ = fruit;
  } else if (!setup.object.empty() && setup.object != "stain") {
    return absl::NotFoundError("unknown object \"" + setup.object + "\" for wipe (stain)");
  }
  seed_ = setup.seed;
  time_limit_s_ = setup.time_limit_s;
  steps_ = 0;
  done_ = false;
  score_ = 0.0;
  outcome_.clear();
  failed_grasps_ = 0;
  in_contact_ = false;
  closing_ = false;
  grip_offset_m_.setZero();

  failure_.clear();
  pressing_without_contact_s_ = 0.0;
  since_erased_s_ = 0.0;
  pressing_clean_s_ = 0.0;
  // The rail's settle comes from its own stream of the episode seed, so the scene (fruit, stain)
  // drawn from `rng` is the one the same seed gave before the settle existed.
  std::mt19937_64 settle_rng(setup.seed ^ 0x5e771e5e771e5e77ULL);
  Eigen::Vector3d settle;
  for (int i = 0; i < 3; ++i) {
    settle[i] =
        Uniform(settle_rng, -params_.arm.rail_settle_max_m[i], params_.arm.rail_settle_max_m[i]);
  }
  std::mt19937_64 rng(setup.seed);
  arm_.Reset(PoseAt(params_.home_m), settle);
  commanded_ = core::GripperAction{};
  commanded_.pose = PoseAt(params_.home_m);
  if (task_ == Task::kHarvest) {
    aperture_m_ = params_.gripper.max_aperture_m;
    commanded_.gripper_opening = 1.0;
    const HarvestParams& h = params_.harvest;
    const double x = Uniform(rng, h.area_min_x_m, h.area_max_x_m);
    hang_point_m_ = Eigen::Vector3d(x, h.rope_y_m, HangingZ(x));
    fruit_center_m_ = hang_point_m_;
    fruit_state_ = FruitState::kHanging;
    stain_ = Stain{};
  } else {
    aperture_m_ = 0.0;
    commanded_.gripper_opening = 0.0;
    const WipeParams& w = params_.wipe;
    stain_ = Stain{};
    stain_.diameter_m = Uniform(rng, w.stain_min_diameter_m, w.stain_max_diameter_m);
    stain_.center_xz_m = Eigen::Vector2d(Uniform(rng, w.stain_min_x_m, w.stain_max_x_m),
                                         Uniform(rng, w.stain_min_z_m, w.stain_max_z_m));
    stain_.cell_m = w.mask_cell_m;
    stain_.side_cells = static_cast<int>(std::ceil(stain_.diameter_m / stain_.cell_m)) + 2;
    const double half_extent = 0.5 * (stain_.side_cells - 1) * stain_.cell_m;
    stain_.origin_xz_m = stain_.center_xz_m - Eigen::Vector2d(half_extent, half_extent);
    stain_.ink.assign(static_cast<size_t>(stain_.side_cells) * stain_.side_cells, 0);
    const double radius = 0.5 * stain_.diameter_m;
    for (int row = 0; row < stain_.side_cells; ++row) {
      for (int col = 0; col < stain_.side_cells; ++col) {
        const Eigen::Vector2d cell = stain_.origin_xz_m + stain_.cell_m * Eigen::Vector2d(col, row);
        if ((cell - stain_.center_xz_m).norm() <= radius) {
          stain_.ink[static_cast<size_t>(row) * stain_.side_cells + col] = 1;
          ++stain_.total_cells;
        }
      }
    }
    stain_.remaining_cells = stain_.total_cells;
    fruit_center_m_.setZero();
  }
  previous_aperture_m_ = aperture_m_;
  close_start_aperture_m_ = aperture_m_;
  return absl::OkStatus();
}

void SimWorld::Step(const core::GripperAction& target, double period_s) {
  const double dt = params_.arm.internal_step_s;
  const int substeps = std::max(1, static_cast<int>(std::llround(period_s / dt)));
  commanded_ = target;
  const int ink_before = stain_.remaining_cells;
  for (int i = 0; i < substeps; ++i) SubStep(target, dt);
  if (!done_ && task_ == Task::kWipe) {
    since_erased_s_ = stain_.remaining_cells < ink_before ? 0.0 : since_erased_s_ + period_s;
    const bool on_clean_board =
        in_contact_ && !InkWithin(Heading().x(), 0.5 * params_.wipe.patch_width_m);
    pressing_clean_s_ = on_clean_board ? pressing_clean_s_ + period_s : 0.0;
    const bool meant_to_press =
        target.pose.translation_m.y() >= params_.wipe.board_y_m - params_.wipe.press_intent_m;
    pressing_without_contact_s_ =
        meant_to_press && !in_contact_ ? pressing_without_contact_s_ + period_s : 0.0;
    if (pressing_without_contact_s_ >= params_.wipe.shallow_contact_s) {
      failure_ = "shallow_contact";
    }
  }
}

Eigen::Vector3d SimWorld::Heading() const {
  return commanded_.pose.translation_m - arm_.static_error();
}

void SimWorld::SubStep(const core::GripperAction& target, double dt_s) {
  const double stop_y =
      task_ == Task::kWipe ? params_.wipe.board_y_m : std::numeric_limits<double>::infinity();
  arm_.Step(target.pose, dt_s, stop_y);
  StepGripper(target.gripper_opening, dt_s);
  if (!done_) {
    if (task_ == Task::kHarvest) {
      StepHarvest();
    } else {
      StepWipe();
    }
  }
  ++steps_;
  if (!done_ && time_s() >= time_limit_s_ - 1e-9) {
    double score = 0.0;
    if (task_ == Task::kHarvest) {
      // Off the hook and not yet in the box: picked only.
      score = fruit_state_ == FruitState::kCarried ? 0.5 : 0.0;
    } else {
      score = stain_.ErasedFraction() > 0.5 ? 0.5 : 0.0;
    }
    if (task_ == Task::kWipe) {
      // Ink left after the cloth touched it is a miss; never touching, a shallow press or none.
      if (stain_.remaining_cells < stain_.total_cells) failure_ = "miss";
    }
    if (failure_.empty()) failure_ = "timeout";
    Finish(score, "timeout");
  }
}

double SimWorld::HeldAperture() const {
  // A fruit wider than the jaws' stroke is foam and is held squeezed 1 mm per side.
  return std::min(fruit_.diameter_m, params_.gripper.max_aperture_m - 0.002);
}

void SimWorld::StepGripper(double commanded_opening, double dt_s) {
  const GripperParams& g = params_.gripper;
  const double target = std::clamp(commanded_opening, 0.0, 1.0) * g.max_aperture_m;
  const double max_change = params_.arm.jaw_rate_per_s * g.max_aperture_m * dt_s;
  previous_aperture_m_ = aperture_m_;
  double next = aperture_m_ + std::clamp(target - aperture_m_, -max_change, max_change);
  const bool holding =
      fruit_state_ == FruitState::kGraspedHooked || fruit_state_ == FruitState::kCarried;
  if (task_ == Task::kHarvest && holding)
    next = std::max(next, std::min(aperture_m_, HeldAperture()));
  const bool now_closing = next < aperture_m_;
  if (now_closing && !closing_) close_start_aperture_m_ = aperture_m_;
  closing_ = now_closing;
  aperture_m_ = next;
}

Eigen::Vector3d SimWorld::FruitInGripper() const {
  const core::Pose tcp = arm_.actual_pose();
  return tcp.rotation.inverse() * (fruit_center_m_ - tcp.translation_m);
}

void SimWorld::NoteFailure(const char* cause) {
  if (failure_.empty()) failure_ = cause;
}

void SimWorld::StepHarvest() {
  const HarvestParams& h = params_.harvest;
  const core::Pose tcp = arm_.actual_pose();
  const double held = HeldAperture();
  switch (fruit_state_) {
    case FruitState::kHanging: {
      if (closing_ && aperture_m_ <= held && previous_aperture_m_ > held) {
        const Eigen::Vector3d relative = FruitInGripper();
        const GraspResult result =
            EvaluateGrasp(params_.gripper, fruit_radius_m(), relative, close_start_aperture_m_);
        if (result == GraspResult::kCaptured) {
          fruit_state_ = FruitState::kGraspedHooked;
          // The closing jaws centre the fruit between them.
          grip_offset_m_ = Eigen::Vector3d(0.0, relative.y(), relative.z());
          aperture_m_ = held;
        } else if (result == GraspResult::kSlipped) {
          ++failed_grasps_;
          NoteFailure("misaligned_grasp");
        } else {
          // Closed on air: short of the fruit (its depth not reached), or beside or above it.
          const double depth_reach = 0.5 * params_.gripper.finger_length_m + fruit_radius_m();
          NoteFailure(std::abs(relative.y()) >= depth_reach ? "early_close" : "missed_fruit");
        }
      }
      break;
    }
    case FruitState::kGraspedHooked:
    case FruitState::kCarried: {
      fruit_center_m_ = tcp.translation_m + tcp.rotation * grip_offset_m_;
      const bool released = aperture_m_ > held + 0.001;
      if (fruit_state_ == FruitState::kGraspedHooked) {
        // The hook slides along the rope in x; it holds against pulls in y and down.
        hang_point_m_ =
            Eigen::Vector3d(fruit_center_m_.x(), h.rope_y_m, HangingZ(fruit_center_m_.x()));
        const Eigen::Vector3d pull = fruit_center_m_ - hang_point_m_;
        if (released || std::abs(pull.y()) > h.tear_y_m || pull.z() < -h.tear_down_m) {
          NoteFailure(released ? "released_hooked" : "stem_tear");
          fruit_state_ = FruitState::kHanging;
          fruit_center_m_ = hang_point_m_;
        } else if (pull.z() >= h.unhook_lift_m) {
          fruit_state_ = FruitState::kCarried;
        }
        break;
      }
      if (released) {
        const Eigen::Vector2d in_box = fruit_center_m_.head<2>() - h.box_center_xy_m;
        const double half = 0.5 * h.box_inner_m - fruit_radius_m();
        const bool over_box = std::abs(in_box.x()) <= half && std::abs(in_box.y()) <= half &&
                              fruit_center_m_.z() > h.box_base_z_m + h.box_height_m;
        if (over_box) {
          fruit_state_ = FruitState::kInBox;
          fruit_center_m_ = Eigen::Vector3d(h.box_center_xy_m.x() + in_box.x(),
                                            h.box_center_xy_m.y() + in_box.y(),
                                            h.box_base_z_m + fruit_radius_m());
          Finish(1.0, "success");
        } else {
          fruit_state_ = FruitState::kDropped;
          NoteFailure("dropped");
          fruit_center_m_.z() = fruit_radius_m();
          Finish(0.5, "partial");
        }
        break;
      }
      const Eigen::Vector3d curl = hook_curl_m();
      const double rope_z = RopeZ(curl.x());
      const bool over_rope = std::abs(fruit_center_m_.y() - h.rope_y_m) <= h.hook_clear_y_m;
      if (over_rope && curl.z() <= rope_z && curl.z() >= rope_z - h.rehook_depth_m) {
        NoteFailure("rehooked");
        fruit_state_ = FruitState::kGraspedHooked;
        hang_point_m_ = Eigen::Vector3d(curl.x(), h.rope_y_m, HangingZ(curl.x()));
      }
      break;
    }
    case FruitState::kInBox:
    case FruitState::kDropped:
      break;
  }
}

void SimWorld::StepWipe() {
  const WipeParams& w = params_.wipe;
  const Eigen::Vector3d free = arm_.free_position();
  in_contact_ = free.y() >= w.board_y_m + w.contact_press_m;
  if (in_contact_) {
    const core::Pose tcp = arm_.actual_pose();
    const double x0 = tcp.translation_m.x() - 0.5 * w.patch_width_m;
    const double x1 = tcp.translation_m.x() + 0.5 * w.patch_width_m;
    const double z0 = tcp.translation_m.z() - 0.5 * w.patch_height_m;
    const double z1 = tcp.translation_m.z() + 0.5 * w.patch_height_m;
    const auto col_of = [&](double x) { return (x - stain_.origin_xz_m.x()) / stain_.cell_m; };
    const auto row_of = [&](double z) { return (z - stain_.origin_xz_m.y()) / stain_.cell_m; };
    const int col_begin = std::max(0, static_cast<int>(std::ceil(col_of(x0))));
    const int col_end = std::min(stain_.side_cells - 1, static_cast<int>(std::floor(col_of(x1))));
    const int row_begin = std::max(0, static_cast<int>(std::ceil(row_of(z0))));
    const int row_end = std::min(stain_.side_cells - 1, static_cast<int>(std::floor(row_of(z1))));
    for (int row = row_begin; row <= row_end; ++row) {
      for (int col = col_begin; col <= col_end; ++col) {
        uint8_t& cell = stain_.ink[static_cast<size_t>(row) * stain_.side_cells + col];
        if (cell != 0) {
          cell = 0;
          --stain_.remaining_cells;
        }
      }
    }
  }
  if (stain_.remaining_cells == 0) Finish(1.0, "success");
}

void SimWorld::Finish(double score, const std::string& outcome) {
  done_ = true;
  score_ = score;
  outcome_ = outcome;
  if (score >= 1.0) failure_.clear();
}

SimWorld::Guidance SimWorld::HarvestGuidance() const {
  const HarvestParams& h = params_.harvest;
  const core::Pose tcp = arm_.actual_pose();
  Guidance guidance;
  guidance.desired = tcp;
  switch (fruit_state_) {
    case FruitState::kHanging: {
      const Eigen::Vector3d relative = FruitInGripper();
      const bool in_zone = relative.y() > -h.grasp_zone_y_m && relative.y() < h.grasp_zone_y_m;
      guidance.phase = in_zone ? "grasp" : "approach";
      guidance.progress = in_zone ? 0.2 : 0.0;
      guidance.desired.translation_m = fruit_center_m_;
      guidance.task_error_m = std::hypot(relative.x(), relative.z());
      // Heading for a failed grasp: the jaws are shut on nothing; or they are closing where a
      // grasp now would not hold; or, near the fruit, a grasp at its depth with the gripper
      // where the arm is heading would not (an ordinary approach, still short in depth but
      // aligned, is not failing).
      const Eigen::Vector3d heading = tcp.rotation.inverse() * (fruit_center_m_ - Heading());
      const Eigen::Vector3d at_depth(heading.x(), 0.0, heading.z());
      const bool jaws_shut = aperture_m_ <= HeldAperture();
      const bool closing =
          commanded_.gripper_opening * params_.gripper.max_aperture_m < aperture_m_ - 1e-4;
      const double open = params_.gripper.max_aperture_m;
      guidance.failing =
          jaws_shut ||
          (closing && EvaluateGrasp(params_.gripper, fruit_radius_m(), relative,
                                    closing_ ? close_start_aperture_m_ : aperture_m_) !=
                          GraspResult::kCaptured) ||
          (in_zone && EvaluateGrasp(params_.gripper, fruit_radius_m(), at_depth, open) !=
                          GraspResult::kCaptured);
      break;
    }
    case FruitState::kGraspedHooked: {
      guidance.phase = "lift";
      guidance.progress = 0.4;
      const double needed = hang_point_m_.z() + h.unhook_lift_m + 0.003 - fruit_center_m_.z();
      guidance.desired.translation_m.z() += needed;
      guidance.task_error_m = std::max(0.0, needed);
      // Heading for a stem tear: the fruit, carried to where the arm is heading, would be pulled
      // off its hook in y or down.
      const Eigen::Vector3d pull = Heading() + tcp.rotation * grip_offset_m_ - hang_point_m_;
      guidance.failing = std::abs(pull.y()) > h.tear_y_m || pull.z() < -h.tear_down_m;
      break;
    }
    case FruitState::kCarried: {
      const double clear_y = h.rope_y_m - h.hook_clear_y_m - 0.02;
      const bool clear = std::abs(fruit_center_m_.y() - h.rope_y_m) > h.hook_clear_y_m;
      const Eigen::Vector3d offset = fruit_center_m_ - tcp.translation_m;
      if (!clear) {
        guidance.phase = "retreat";
        guidance.progress = 0.6;
        guidance.desired.translation_m.y() = clear_y - offset.y();
        guidance.task_error_m =
            std::max(0.0, fruit_center_m_.y() - (h.rope_y_m - h.hook_clear_y_m));
        guidance.failing = hook_curl_m().z() < RopeZ(fruit_center_m_.x()) + 0.005;
      } else {
        guidance.phase = "place";
        guidance.progress = 0.8;
        const Eigen::Vector3d above_box(h.box_center_xy_m.x(), h.box_center_xy_m.y(),
                                        h.box_base_z_m + h.box_height_m + fruit_radius_m() + 0.03);
        guidance.desired.translation_m = above_box - offset;
        guidance.task_error_m = (fruit_center_m_ - above_box).norm();
      }
      break;
    }
    case FruitState::kInBox:
    case FruitState::kDropped:
      guidance.phase = "done";
      guidance.progress = fruit_state_ == FruitState::kInBox ? 1.0 : 0.6;
      break;
  }
  return guidance;
}

bool SimWorld::InkWithin(double x_m, double half_width_m) const {
  bool found = false;
  ForEachInkCell(stain_, [&](const Eigen::Vector2d& cell) {
    found = found || std::abs(cell.x() - x_m) <= half_width_m;
  });
  return found;
}

SimWorld::WipeStroke SimWorld::NextWipeStroke() const {
  const WipeParams& w = params_.wipe;
  const double band_half_width = 0.5 * w.patch_width_m - w.stroke_margin_m;
  double min_x = std::numeric_limits<double>::infinity();
  double max_x = -std::numeric_limits<double>::infinity();
  ForEachInkCell(stain_, [&](const Eigen::Vector2d& cell) {
    min_x = std::min(min_x, cell.x());
    max_x = std::max(max_x, cell.x());
  });
  // Ink narrower than the band in one stroke through its middle; wider ink from its left edge,
  // so each stroke clears the leftmost band and the next starts where it ended.
  WipeStroke stroke;
  stroke.x_m =
      max_x - min_x <= 2.0 * band_half_width ? 0.5 * (min_x + max_x) : min_x + band_half_width;
  stroke.bottom_z_m = std::numeric_limits<double>::infinity();
  stroke.top_z_m = -std::numeric_limits<double>::infinity();
  ForEachInkCell(stain_, [&](const Eigen::Vector2d& cell) {
    if (std::abs(cell.x() - stroke.x_m) > band_half_width + 1e-9) return;
    stroke.bottom_z_m = std::min(stroke.bottom_z_m, cell.y());
    stroke.top_z_m = std::max(stroke.top_z_m, cell.y());
  });
  return stroke;
}

SimWorld::Guidance SimWorld::WipeGuidance() const {
  const WipeParams& w = params_.wipe;
  const core::Pose tcp = arm_.actual_pose();
  Guidance guidance;
  guidance.desired = tcp;
  guidance.progress = stain_.ErasedFraction();
  if (stain_.remaining_cells == 0) {
    guidance.phase = "done";
    return guidance;
  }
  // The expert's stroke: in front of the board below the band's ink, pressed, then up past its
  // top. Until 2026-12-16 (issue 11) it aimed at the mean x of all the remaining ink, which
  // after a stroke through the middle of a stain wider than the cloth lies on clean board
  // between the two remnants: replayed, 40 of the 60 teleop demonstrations of seeds 1-3 pressed
  // there until the time limit.
  const WipeStroke stroke = NextWipeStroke();
  const double start_z = stroke.bottom_z_m - 0.5 * w.patch_height_m;
  const double end_z = stroke.top_z_m + 0.5 * w.patch_height_m;
  const Eigen::Vector2d tip_xz(tcp.translation_m.x(), tcp.translation_m.z());
  const bool on_stroke = std::abs(tip_xz.x() - stroke.x_m) <= w.stroke_margin_m &&
                         tip_xz.y() <= end_z + w.stroke_margin_m;
  // Heading for a miss: pressing with no ink left in the cloth's x band where the arm is
  // heading (for clean_press_s); pressing without touching (a shallow press); or nothing erased
  // for stalled_s.
  guidance.failing = pressing_clean_s_ >= w.clean_press_s ||
                     pressing_without_contact_s_ >= w.shallow_contact_s ||
                     since_erased_s_ >= w.stalled_s;
  if (in_contact_) {
    // On the stroke: wipe on up; off it (beside the band, or past its ink): lift off towards
    // the next stroke's start.
    guidance.phase = "erase";
    guidance.desired.translation_m =
        on_stroke ? Eigen::Vector3d(stroke.x_m, w.board_y_m + w.expert_press_m, end_z)
                  : Eigen::Vector3d(stroke.x_m, w.board_y_m - w.align_standoff_m, start_z);
  } else if ((tip_xz - Eigen::Vector2d(stroke.x_m, start_z)).norm() <= w.contact_zone_m) {
    guidance.phase = "contact";
    guidance.desired.translation_m =
        Eigen::Vector3d(stroke.x_m, w.board_y_m + w.expert_press_m, start_z);
  } else {
    guidance.phase = stain_.remaining_cells < stain_.total_cells ? "check" : "align";
    guidance.desired.translation_m =
        Eigen::Vector3d(stroke.x_m, w.board_y_m - w.align_standoff_m, start_z);
  }
  guidance.task_error_m = (guidance.desired.translation_m - tcp.translation_m).norm();
  return guidance;
}

TaskStatus SimWorld::Status() const {
  TaskStatus status;
  const Guidance guidance = task_ == Task::kHarvest ? HarvestGuidance() : WipeGuidance();
  status.phase = done_ ? "done" : guidance.phase;
  status.progress = guidance.progress;
  status.done = done_;
  status.score = score_;
  status.outcome = outcome_;
  status.failure = done_ ? failure_ : "";
  return status;
}

SimGroundTruth SimWorld::GroundTruth() const {
  const Guidance guidance = task_ == Task::kHarvest ? HarvestGuidance() : WipeGuidance();
  SimGroundTruth truth;
  if (task_ == Task::kHarvest) {
    truth.object_pose = PoseAt(fruit_center_m_);
  } else {
    truth.object_pose = PoseAt(
        Eigen::Vector3d(stain_.center_xz_m.x(), params_.wipe.board_y_m, stain_.center_xz_m.y()));
  }
  truth.task_error_m = guidance.task_error_m;
  truth.desired_pose = guidance.desired;
  truth.pose_error.translation_m = arm_.static_error();
  truth.failing = !done_ && guidance.failing;
  return truth;
}

}  // namespace drc::arm::sim
