#ifndef DRC_ARM_AGENT_SIM_SIM_PARAMS_H_
#define DRC_ARM_AGENT_SIM_SIM_PARAMS_H_

// Every parameter of the simulated arm and its two tasks, with the defaults documented (with
// their reasons) in docs/simulation.md. Units are in the names; frames as in that document:
// x along the rope, y forward, z up; poses are of the tool centre point (TCP).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string_view>

#include "absl/status/statusor.h"

namespace drc::arm::sim {

enum class Task { kHarvest, kWipe };

// "harvest" or "wipe"; INVALID_ARGUMENT for anything else.
absl::StatusOr<Task> ParseTask(std::string_view name);
std::string_view TaskName(Task task);

struct ArmParams {
  double internal_step_s = 0.005;
  double tracking_time_constant_s = 0.08;
  double max_speed_m_s = 0.15;
  double max_angular_speed_rad_s = 1.5;
  Eigen::Vector3d backlash_m{0.002, 0.002, 0.001};
  double rail_mid_deflection_m = 0.004;
  double rail_left_support_x_m = -0.6;
  double rail_span_m = 1.2;
  double arm_deflection_ref_m = 0.002;
  double arm_deflection_ref_reach_m = 0.35;
  // The part of the suspended rail's deformation at the arm's carriage that changes from episode
  // to episode and that no encoder measures (docs/simulation.md, "Rail settle per episode"): a
  // displacement of the whole arm, each axis drawn uniformly in +-this from the episode seed.
  Eigen::Vector3d rail_settle_max_m{0.008, 0.003, 0.008};
  // Normalised opening per second (full stroke in 0.5 s).
  double jaw_rate_per_s = 2.0;
};

struct GripperParams {
  double max_aperture_m = 0.020;
  double pad_height_m = 0.012;
  double finger_length_m = 0.030;
  double jaw_thickness_m = 0.005;
  double friction = 0.5;
};

struct FruitSpec {
  std::string_view name;
  double diameter_m;
  // Colour as OpenCV's B, G, R.
  std::array<uint8_t, 3> bgr;
};

inline constexpr std::array<FruitSpec, 3> kFruits = {{
    {"raspberry", 0.016, {60, 30, 200}},
    {"orange_tomato", 0.022, {20, 120, 245}},
    {"green_tomato", 0.020, {50, 170, 110}},
}};

// The fruit of that name ("" = raspberry); NOT_FOUND otherwise.
absl::StatusOr<FruitSpec> FindFruit(std::string_view name);

struct HarvestParams {
  double rope_y_m = 0.30;
  double rope_anchor_x_m = 0.40;
  double rope_anchor_z_m = 0.40;
  double rope_sag_m = 0.020;
  double rope_thickness_m = 0.004;
  double area_min_x_m = -0.12;
  double area_max_x_m = 0.12;
  double hook_length_m = 0.025;
  double unhook_lift_m = 0.012;
  double tear_y_m = 0.010;
  double tear_down_m = 0.005;
  double hook_clear_y_m = 0.010;
  double rehook_depth_m = 0.015;
  Eigen::Vector2d box_center_xy_m{0.20, 0.10};
  double box_inner_m = 0.080;
  double box_outer_m = 0.090;
  double box_base_z_m = 0.15;
  double box_height_m = 0.060;
  // Within this distance in y of the fruit the phase is "grasp" rather than "approach".
  double grasp_zone_y_m = 0.040;
};

struct WipeParams {
  double board_y_m = 0.32;
  double board_min_x_m = -0.25;
  double board_max_x_m = 0.25;
  double board_min_z_m = 0.15;
  double board_max_z_m = 0.50;
  double board_thickness_m = 0.015;
  double stain_min_diameter_m = 0.020;
  double stain_max_diameter_m = 0.035;
  double stain_min_x_m = -0.08;
  double stain_max_x_m = 0.08;
  double stain_min_z_m = 0.24;
  double stain_max_z_m = 0.38;
  std::array<uint8_t, 3> stain_bgr{40, 40, 200};
  double mask_cell_m = 0.0005;
  double patch_width_m = 0.024;
  double patch_height_m = 0.016;
  double contact_press_m = 0.001;
  // Where the ideal expert aligns (in front of the board) and how hard it presses.
  double align_standoff_m = 0.020;
  double expert_press_m = 0.003;
  double contact_zone_m = 0.005;
  // The cloth counts as meant to press once the commanded target is within this of the board
  // face (or beyond it); pressing for shallow_contact_s without contact is a shallow press.
  double press_intent_m = 0.002;
  double shallow_contact_s = 0.5;
  // The ideal expert wipes one stroke at a time, each over a band of the cloth's width less
  // stroke_margin_m on each side (the expert's 3 mm tolerance plus 1 mm): through the
  // remaining ink's middle when it is narrower than that band, else from its left edge; the
  // cloth is on the stroke within stroke_margin_m of its x.
  double stroke_margin_m = 0.004;
  // Pressing with no ink left in the cloth's band for clean_press_s is failing: at the top of a
  // stroke the cloth stays pressed a few steps before it lifts, which is no reason to step in
  // (the same wait as for a shallow press).
  double clean_press_s = 0.5;
  // No ink erased for stalled_s since the last erasure (or the start) while ink remains is
  // failing: a person sees an arm that presses, hovers or idles and achieves nothing. Twice
  // the expert's approach from home (about 4 s); a stroke and the move to the next take ~3 s.
  double stalled_s = 8.0;
};

struct SimParams {
  ArmParams arm;
  GripperParams gripper;
  HarvestParams harvest;
  WipeParams wipe;
  Eigen::Vector3d home_m{0.0, 0.10, 0.30};
};

}  // namespace drc::arm::sim

#endif  // DRC_ARM_AGENT_SIM_SIM_PARAMS_H_
