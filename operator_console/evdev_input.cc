#include "operator_console/evdev_input.h"

#include <fcntl.h>
#include <libevdev/libevdev.h>
#include <linux/input.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/status_macros.h"

namespace drc::console {
namespace {

constexpr std::array<const char*, 6> kHandleAxes = {"x", "y", "z", "rx", "ry", "rz"};
constexpr std::array<const char*, 6> kDeviceAxes = {"X", "Y", "Z", "RX", "RY", "RZ"};

}  // namespace

absl::Status ParseAxisMap(const std::string& spec, EvdevConfig& config) {
  for (absl::string_view part : absl::StrSplit(spec, ',', absl::SkipWhitespace())) {
    std::pair<std::string, std::string> kv = absl::StrSplit(part, '=');
    const std::string axis = absl::AsciiStrToLower(absl::StripAsciiWhitespace(kv.first));
    std::string device = absl::AsciiStrToUpper(absl::StripAsciiWhitespace(kv.second));
    double sign = 1.0;
    if (!device.empty() && (device[0] == '-' || device[0] == '+')) {
      sign = device[0] == '-' ? -1.0 : 1.0;
      device.erase(0, 1);
    }
    const auto handle_it = std::find(kHandleAxes.begin(), kHandleAxes.end(), axis);
    const auto device_it = std::find(kDeviceAxes.begin(), kDeviceAxes.end(), device);
    if (handle_it == kHandleAxes.end() || device_it == kDeviceAxes.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat("bad axis mapping '", part,
                       "' (want e.g. x=-Y; handle axes x y z rx ry rz, "
                       "device axes X Y Z RX RY RZ)"));
    }
    const size_t i = static_cast<size_t>(handle_it - kHandleAxes.begin());
    config.axis_codes[i] = static_cast<int>(device_it - kDeviceAxes.begin());
    config.axis_signs[i] = sign;
  }
  return absl::OkStatus();
}

absl::StatusOr<int> ParseKeyCode(const std::string& name) {
  int number = 0;
  if (absl::SimpleAtoi(name, &number) && number >= 0 && number <= KEY_MAX) return number;
  const int code = libevdev_event_code_from_name(EV_KEY, name.c_str());
  if (code < 0) {
    return absl::InvalidArgumentError(absl::StrCat("unknown key or button '", name,
                                                   "' (names as in linux/input.h: BTN_0, KEY_B)"));
  }
  return code;
}

EvdevMapper::EvdevMapper(const EvdevConfig& config) : config_(config) {}

void EvdevMapper::SetAbsRange(int code, int minimum, int maximum) {
  if (code < 0 || code >= 6 || maximum <= minimum) return;
  abs_min_[code] = minimum;
  abs_max_[code] = maximum;
  has_abs_range_[code] = true;
  raw_[code] = 0.5 * (minimum + maximum);
}

double EvdevMapper::Deflection(int axis, int64_t at_ns) const {
  const int code = config_.axis_codes[axis];
  if (code < 0 || code >= 6) return 0.0;
  double normalized = 0.0;
  if (relative_[code]) {
    if (at_ns - reported_ns_[code] > static_cast<int64_t>(config_.rel_hold_s * 1e9)) return 0.0;
    normalized = raw_[code] / config_.rel_full_scale;
  } else if (has_abs_range_[code]) {
    const double centre = 0.5 * (abs_min_[code] + abs_max_[code]);
    const double half = 0.5 * (abs_max_[code] - abs_min_[code]);
    normalized = (raw_[code] - centre) / half;
  } else {
    return 0.0;
  }
  normalized = std::clamp(normalized, -1.0, 1.0);
  const double magnitude = std::abs(normalized);
  if (magnitude < config_.deadzone) return 0.0;
  // Rescale past the deadzone so the speed starts from zero at its edge.
  const double scaled = (magnitude - config_.deadzone) / (1.0 - config_.deadzone);
  return config_.axis_signs[axis] * std::copysign(scaled, normalized);
}

void EvdevMapper::Integrate(int64_t now_ns) {
  const bool effective = PedalEffective();
  if (effective && !was_effective_) {
    // Pedal down: the clutch engages here, from zero.
    state_ = HandleState();
    state_.pedal = true;
    integrated_ns_ = now_ns;
  }
  if (!effective) {
    state_ = HandleState();
    was_effective_ = false;
    integrated_ns_ = now_ns;
    return;
  }
  was_effective_ = true;
  if (now_ns <= integrated_ns_) return;
  const double dt = (now_ns - integrated_ns_) * 1e-9;
  // Relative axes are integrated only over the time their last report still holds.
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 6; ++axis) {
    const int code = config_.axis_codes[axis];
    double seconds = dt;
    if (code >= 0 && code < 6 && relative_[code]) {
      const int64_t valid_until =
          reported_ns_[code] + static_cast<int64_t>(config_.rel_hold_s * 1e9);
      seconds = std::max<int64_t>(0, std::min(now_ns, valid_until) - integrated_ns_) * 1e-9;
    }
    const double d = Deflection(axis, integrated_ns_);
    if (axis < 3) {
      translation[axis] = d * config_.max_speed_mps * seconds;
    } else {
      rotation[axis - 3] = d * config_.max_rate_radps * seconds;
    }
  }
  state_.displacement.translation_m += translation;
  state_.displacement.rotation_rad =
      core::LogSO3(core::ExpSO3(rotation) * core::ExpSO3(state_.displacement.rotation_rad));
  integrated_ns_ = now_ns;
}

void EvdevMapper::OnEvent(int type, int code, int value, int64_t now_ns) {
  // Integrate with the old values up to this event, then take the new one.
  Integrate(now_ns);
  if ((type == EV_REL || type == EV_ABS) && code >= 0 && code < 6) {
    raw_[code] = value;
    relative_[code] = type == EV_REL;
    reported_ns_[code] = now_ns;
    return;
  }
  if (type != EV_KEY || value == 2) return;  // 2 = autorepeat
  if (code == config_.pedal_code) {
    physical_pedal_ = value != 0;
    if (!physical_pedal_) gate_closed_ = false;
    Integrate(now_ns);
    return;
  }
  if (code == config_.gripper_code && value == 1 && PedalEffective()) {
    gripper_opening_ = gripper_opening_ > 0.5 ? 0.0 : 1.0;
    state_.has_gripper = true;
    state_.gripper_opening = gripper_opening_;
  }
}

HandleState EvdevMapper::State(int64_t now_ns) {
  Integrate(now_ns);
  return state_;
}

void EvdevMapper::ForceRelease() {
  gate_closed_ = physical_pedal_;
  state_ = HandleState();
  was_effective_ = false;
}

EvdevSource::EvdevSource(std::string path, const EvdevConfig& config)
    : path_(std::move(path)), config_(config), mapper_(config) {}

EvdevSource::~EvdevSource() { CloseDevice(); }

absl::StatusOr<std::unique_ptr<EvdevSource>> EvdevSource::Open(const std::string& path,
                                                               const EvdevConfig& config) {
  std::unique_ptr<EvdevSource> source(new EvdevSource(path, config));
  DRC_RETURN_IF_ERROR(source->OpenDevice());
  return source;
}

absl::Status EvdevSource::OpenDevice() {
  CloseDevice();
  const int fd = ::open(path_.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int error = errno;
    const std::string message = absl::StrCat("cannot open ", path_, ": ", std::strerror(error));
    if (error == ENOENT || error == ENODEV) return absl::NotFoundError(message);
    if (error == EACCES || error == EPERM) return absl::PermissionDeniedError(message);
    return absl::UnavailableError(message);
  }
  libevdev* device = nullptr;
  const int rc = libevdev_new_from_fd(fd, &device);
  if (rc < 0) {
    ::close(fd);
    return absl::FailedPreconditionError(
        absl::StrCat(path_, " is not an input device: ", std::strerror(-rc)));
  }
  fd_ = fd;
  device_ = device;
  name_ = libevdev_get_name(device) ? libevdev_get_name(device) : "";
  for (int code = 0; code < 6; ++code) {
    if (const input_absinfo* info = libevdev_get_abs_info(device, code)) {
      mapper_.SetAbsRange(code, info->minimum, info->maximum);
      mapper_.OnEvent(EV_ABS, code, info->value, 0);
    }
  }
  // Whatever state the pedal is in now, it has to be pressed anew.
  mapper_.ForceRelease();
  return absl::OkStatus();
}

void EvdevSource::CloseDevice() {
  if (device_ != nullptr) libevdev_free(device_);
  device_ = nullptr;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

absl::StatusOr<HandleState> EvdevSource::Poll(int64_t wall_ns) {
  if (device_ == nullptr) return absl::UnavailableError(absl::StrCat(path_, " is gone"));
  input_event event;
  unsigned int flags = LIBEVDEV_READ_FLAG_NORMAL;
  while (true) {
    const int rc = libevdev_next_event(device_, flags, &event);
    if (rc == LIBEVDEV_READ_STATUS_SUCCESS) {
      mapper_.OnEvent(event.type, event.code, event.value, wall_ns);
      continue;
    }
    if (rc == LIBEVDEV_READ_STATUS_SYNC) {
      // The kernel's buffer overflowed: replay the device's state, then read normally again.
      flags = LIBEVDEV_READ_FLAG_SYNC;
      mapper_.OnEvent(event.type, event.code, event.value, wall_ns);
      continue;
    }
    if (rc == -EAGAIN) {
      if (flags == LIBEVDEV_READ_FLAG_SYNC) {
        flags = LIBEVDEV_READ_FLAG_NORMAL;
        continue;
      }
      break;
    }
    // -ENODEV (unplugged) or another read error: the device is gone.
    CloseDevice();
    mapper_.ForceRelease();
    return absl::UnavailableError(absl::StrCat(path_, " disappeared (", std::strerror(-rc), ")"));
  }
  return mapper_.State(wall_ns);
}

absl::Status EvdevSource::Reopen() {
  if (device_ != nullptr) return absl::OkStatus();
  return OpenDevice();
}

std::string EvdevSource::Describe() const {
  const char* pedal = libevdev_event_code_get_name(EV_KEY, config_.pedal_code);
  return absl::StrCat("evdev ", path_, name_.empty() ? "" : " (" + name_ + ")", ", pedal ",
                      pedal ? pedal : absl::StrCat(config_.pedal_code), ": hold to correct");
}

}  // namespace drc::console
