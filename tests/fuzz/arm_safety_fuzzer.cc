// libFuzzer target: nothing an operator, the network or a policy sends moves the arm past its
// safety limits (core/safety_limiter.h, DESIGN.md "Safety").
//
// The input is a script for one core::ArmController, read with FuzzedDataProvider: operator
// inputs as the arm receives them (drc.v1.OperatorInput wire bytes, decoded as the arm decodes
// them) or as raw samples with any double (NaN, infinities, 1e300), policy chunks with any
// values, mode events, parameter changes and new episodes from any start pose (as a backend's
// reading), each followed by control steps.
// After every step the executed target must be finite, inside the workspace box, within the
// speed cap of the previous target, with its opening in [0, 1] and the offset within its caps.

#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/arm_controller.h"
#include "proto/convert.h"
#include "tests/fuzz/fuzz_support.h"

namespace drc::fuzz {
namespace {

// Slack for floating-point rounding in the limiter's own arithmetic.
constexpr double kTolerance = 1e-9;

enum Action : uint8_t {
  kWireInput,
  kRawInput,
  kChunk,
  kModeEvent,
  kParams,
  kReleasePedal,
  kStartEpisode,
  kMaxValue = kStartEpisode,
};

// Any double, the awkward ones often.
double AnyDouble(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 7)) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return std::numeric_limits<double>::infinity();
    case 2:
      return -std::numeric_limits<double>::infinity();
    case 3:
      return in.ConsumeFloatingPoint<double>();  // the whole range, 1e300 included
    default:
      return in.ConsumeFloatingPointInRange<double>(-1.0, 1.0);
  }
}

Eigen::Vector3d AnyVector(FuzzedDataProvider& in) {
  return {AnyDouble(in), AnyDouble(in), AnyDouble(in)};
}

core::GripperAction AnyAction(FuzzedDataProvider& in) {
  core::GripperAction a;
  a.pose.translation_m = AnyVector(in);
  a.pose.rotation = Eigen::Quaterniond(AnyDouble(in), AnyDouble(in), AnyDouble(in), AnyDouble(in));
  a.gripper_opening = AnyDouble(in);
  return a;
}

core::ControllerConfig Config() {
  core::ControllerConfig config;
  config.period_s = 0.1;
  return config;
}

void CheckStep(const core::SafetyLimits& limits, double period_s,
               const core::GripperAction& previous, const core::ControlStep& step) {
  const core::GripperAction& a = step.executed;
  const Eigen::Vector3d& p = a.pose.translation_m;
  const Eigen::Quaterniond& q = a.pose.rotation;
  if (!p.allFinite() || !q.coeffs().allFinite() || !std::isfinite(a.gripper_opening)) {
    Violated("the executed target is not finite");
  }
  if ((p.array() < limits.workspace_min_m.array() - kTolerance).any() ||
      (p.array() > limits.workspace_max_m.array() + kTolerance).any()) {
    Violated("the executed target leaves the workspace box");
  }
  const double moved_m = (p - previous.pose.translation_m).norm();
  if (moved_m > limits.max_speed_mps * period_s + kTolerance) {
    Violated("the executed target moved " + std::to_string(moved_m) + " m in one step");
  }
  const double turned_rad = q.angularDistance(previous.pose.rotation);
  if (turned_rad > limits.max_angular_speed_radps * period_s + 1e-6) {
    Violated("the executed target turned " + std::to_string(turned_rad) + " rad in one step");
  }
  if (std::abs(q.norm() - 1.0) > 1e-6) {
    Violated("the executed rotation is not a unit quaternion: w x y z " + std::to_string(q.w()) +
             " " + std::to_string(q.x()) + " " + std::to_string(q.y()) + " " +
             std::to_string(q.z()) + ", previous norm " +
             std::to_string(previous.pose.rotation.norm()) + ", step " + std::to_string(step.step));
  }
  if (!(a.gripper_opening >= 0.0 && a.gripper_opening <= 1.0)) {
    Violated("the executed gripper opening is outside [0, 1]");
  }
  const core::Offset& v = step.offset;
  if (!v.translation_m.allFinite() || !v.rotation_rad.allFinite() ||
      v.translation_m.norm() > limits.max_offset_translation_m + kTolerance ||
      v.rotation_rad.norm() > limits.max_offset_rotation_rad + kTolerance) {
    Violated("the correction offset exceeds its cap or is not finite");
  }
}

std::vector<std::string> Seeds() {
  // Scripts are FuzzedDataProvider bytes, so a seed is only a start: a few steps of each kind.
  std::vector<std::string> seeds;
  for (uint8_t action = 0; action <= kMaxValue; ++action) {
    std::string seed;
    for (int i = 0; i < 16; ++i) seed.push_back(static_cast<char>(action + 13 * i));
    seed.push_back(static_cast<char>(action));
    seeds.push_back(seed);
  }
  drc::v1::OperatorInput input;
  input.set_arm_id("arm-1");
  input.set_input_seq(1);
  input.set_pedal(true);
  input.mutable_handle_displacement()->set_dx_m(0.04);
  input.mutable_handle_displacement()->set_rz_rad(0.3);
  input.set_method(drc::v1::CORRECTION_METHOD_DRC);
  input.set_decay_rate(0.1);
  input.set_motion_scale(10);
  const std::string wire = input.SerializeAsString();
  std::string seed(1, static_cast<char>(wire.size()));
  seed += wire;
  seed.push_back(static_cast<char>(kWireInput));
  seeds.push_back(seed);
  return seeds;
}

}  // namespace
}  // namespace drc::fuzz

DRC_FUZZ_SEEDS(drc::fuzz::Seeds)

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace core = drc::core;
  namespace fz = drc::fuzz;
  FuzzedDataProvider in(data, size);
  const core::ControllerConfig config = fz::Config();
  core::ArmController controller(config);
  int64_t now_ns = 1'000'000'000;
  const int64_t period_ns = static_cast<int64_t>(config.period_s * 1e9);
  core::GripperAction start;
  start.pose.translation_m = {0.0, 0.0, 0.2};
  if (!controller.StartEpisode(start, now_ns).ok()) fz::Violated("a valid start was refused");
  uint64_t raw_seq = 0;
  for (int round = 0; round < 64 && in.remaining_bytes() > 0; ++round) {
    switch (in.ConsumeEnum<fz::Action>()) {
      case fz::kWireInput: {
        drc::v1::OperatorInput input;
        const std::string wire = in.ConsumeRandomLengthString(256);
        if (input.ParseFromString(wire)) {
          (void)controller.OnOperatorSample(drc::convert::FromProto(input), now_ns);
        }
        break;
      }
      case fz::kRawInput: {
        core::OperatorSample sample;
        sample.input_seq = in.ConsumeBool() ? ++raw_seq : in.ConsumeIntegral<uint64_t>();
        sample.pedal = in.ConsumeBool();
        sample.handle_displacement.translation_m = fz::AnyVector(in);
        sample.handle_displacement.rotation_rad = fz::AnyVector(in);
        sample.has_gripper = in.ConsumeBool();
        sample.gripper_opening = fz::AnyDouble(in);
        if (in.ConsumeBool()) {
          sample.method = static_cast<core::CorrectionMethod>(in.ConsumeIntegralInRange<int>(0, 3));
        }
        sample.decay_rate = fz::AnyDouble(in);
        sample.motion_scale = fz::AnyDouble(in) * 20;
        sample.indexing = in.ConsumeBool();
        (void)controller.OnOperatorSample(sample, now_ns);
        break;
      }
      case fz::kChunk: {
        core::ActionChunk chunk;
        chunk.first_step = controller.step_index() + in.ConsumeIntegralInRange<int64_t>(-4, 4);
        chunk.length = in.ConsumeIntegralInRange<int>(0, core::kMaxPredictionHorizon + 1);
        for (int i = 0; i < std::min(chunk.length, core::kMaxPredictionHorizon); ++i) {
          chunk.actions[i] = fz::AnyAction(in);
        }
        (void)controller.chunks().Offer(chunk);
        break;
      }
      case fz::kModeEvent:
        (void)controller.ApplyModeEvent(
            static_cast<core::ModeEvent>(in.ConsumeIntegralInRange<int>(0, 7)));
        break;
      case fz::kParams: {
        core::CorrectionParams params;
        params.method = static_cast<core::CorrectionMethod>(in.ConsumeIntegralInRange<int>(0, 2));
        params.decay_rate = fz::AnyDouble(in);
        params.motion_scale = fz::AnyDouble(in) * 20;
        params.adaptive_decay = in.ConsumeBool();
        (void)controller.SetParams(params);
        break;
      }
      case fz::kReleasePedal:
        controller.ReleasePedal();
        break;
      case fz::kStartEpisode:
        // As from a backend's measured pose: anything, which the controller must refuse or
        // bring into range (ArmController::StartEpisode).
        (void)controller.StartEpisode(fz::AnyAction(in), now_ns);
        break;
    }
    const int steps = in.ConsumeIntegralInRange<int>(1, 8);
    for (int i = 0; i < steps; ++i) {
      now_ns += in.ConsumeBool() ? period_ns : in.ConsumeIntegralInRange<int64_t>(0, 3 * period_ns);
      const core::GripperAction previous = controller.last_executed();
      const core::ControlStep step = controller.Step(now_ns);
      fz::CheckStep(config.limits, config.period_s, previous, step);
    }
  }
  return 0;
}
