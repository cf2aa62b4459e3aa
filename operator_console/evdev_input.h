#ifndef DRC_OPERATOR_CONSOLE_EVDEV_INPUT_H_
#define DRC_OPERATOR_CONSOLE_EVDEV_INPUT_H_

// `--input evdev:PATH`: Linux input devices through libevdev — a SpaceMouse or a gamepad for the
// six handle axes, and a button, key or USB foot pedal as the hold-to-correct pedal (press =
// engage, release = let go).
//
// Both kinds of 6-DoF device are rate devices: a deflection of the puck or stick moves the
// handle at a speed proportional to it (max_speed_mps / max_rate_radps at full deflection), and
// the session integrates that into the displacement since the pedal went down. Relative axes
// (a SpaceMouse reports EV_REL with the current deflection in each report) count as centred
// when not reported for rel_hold_s; absolute axes (EV_ABS) hold their last value.
//
// EvdevMapper is the pure part (events in, HandleState out), tested without a device;
// EvdevSource reads a device node with it and notices when the device disappears.

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "operator_console/input_source.h"

struct libevdev;

namespace drc::console {

struct EvdevConfig {
  // For each handle axis (x, y, z, rx, ry, rz in the arm's base frame): the device axis code
  // (0..5 = X, Y, Z, RX, RY, RZ, the same numbers for EV_REL and EV_ABS) and its sign. The
  // default suits a SpaceMouse as Linux reports it (X right, Y towards the user, Z down).
  std::array<int, 6> axis_codes = {1, 0, 2, 4, 3, 5};
  std::array<double, 6> axis_signs = {-1.0, -1.0, -1.0, -1.0, -1.0, -1.0};
  // Full deflection of a relative axis (a SpaceMouse reports about +-350).
  double rel_full_scale = 350.0;
  // Deflections below this fraction of full scale count as zero (the puck never rests at 0).
  double deadzone = 0.05;
  // Handle speed at full deflection.
  double max_speed_mps = 0.10;
  double max_rate_radps = 0.5;
  // A relative axis not reported for this long counts as centred.
  double rel_hold_s = 0.1;
  // EV_KEY code of the pedal (BTN_0: a SpaceMouse's left button; a USB foot pedal usually
  // sends a keyboard key, e.g. KEY_B) and of the gripper toggle (-1 = none).
  int pedal_code = 0x100;
  int gripper_code = 0x101;
};

// Parses "x=-Y,y=-X,z=-Z,rx=-RY,ry=-RX,rz=-RZ" into axis_codes/axis_signs; axes not named keep
// their value. INVALID_ARGUMENT names the bad part.
absl::Status ParseAxisMap(const std::string& spec, EvdevConfig& config);
// An EV_KEY code from its name ("BTN_0", "KEY_B") or number; INVALID_ARGUMENT if unknown.
absl::StatusOr<int> ParseKeyCode(const std::string& name);

// Thread-safety: none (one thread).
class EvdevMapper {
 public:
  explicit EvdevMapper(const EvdevConfig& config);

  // Range of an absolute axis (from the device's absinfo); centre = (min + max) / 2.
  void SetAbsRange(int code, int minimum, int maximum);
  // One input event (type, code, value as in linux/input.h) seen at `now_ns`.
  void OnEvent(int type, int code, int value, int64_t now_ns);
  // The handle at `now_ns`, the displacement integrated up to then.
  HandleState State(int64_t now_ns);
  // The pedal counts as up until the physical pedal has been released and pressed again.
  void ForceRelease();

  bool physical_pedal() const { return physical_pedal_; }

 private:
  bool PedalEffective() const { return physical_pedal_ && !gate_closed_; }
  void Integrate(int64_t now_ns);
  // Deflection of handle axis i in [-1, 1] after the deadzone.
  double Deflection(int axis, int64_t at_ns) const;

  EvdevConfig config_;
  // Device axis 0..5: last raw value, whether relative, when reported, abs range.
  std::array<double, 6> raw_{};
  std::array<bool, 6> relative_{};
  std::array<int64_t, 6> reported_ns_{};
  std::array<double, 6> abs_min_{};
  std::array<double, 6> abs_max_{};
  std::array<bool, 6> has_abs_range_{};
  bool physical_pedal_ = false;
  bool gate_closed_ = false;
  bool was_effective_ = false;
  int64_t integrated_ns_ = 0;
  HandleState state_;
  double gripper_opening_ = 1.0;
};

class EvdevSource final : public InputSource {
 public:
  // Opens the device node. NOT_FOUND / PERMISSION_DENIED / FAILED_PRECONDITION (not an input
  // device) with the path in the message.
  static absl::StatusOr<std::unique_ptr<EvdevSource>> Open(const std::string& path,
                                                           const EvdevConfig& config);
  ~EvdevSource() override;

  absl::StatusOr<HandleState> Poll(int64_t wall_ns) override;
  absl::Status Reopen() override;
  void ForceRelease() override { mapper_.ForceRelease(); }
  int fd() const override { return fd_; }
  std::string Describe() const override;

 private:
  EvdevSource(std::string path, const EvdevConfig& config);
  absl::Status OpenDevice();
  void CloseDevice();

  std::string path_;
  EvdevConfig config_;
  EvdevMapper mapper_;
  int fd_ = -1;
  libevdev* device_ = nullptr;
  std::string name_;
};

}  // namespace drc::console

#endif  // DRC_OPERATOR_CONSOLE_EVDEV_INPUT_H_
