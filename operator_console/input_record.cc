#include "operator_console/input_record.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace drc::console {

using nlohmann::json;

std::string SampleToJsonLine(const RecordedSample& sample) {
  const core::Offset& d = sample.handle.displacement;
  json line{{"t_s", sample.t_s},
            {"arm", sample.arm_id},
            {"pedal", sample.handle.pedal},
            {"d",
             {d.translation_m.x(), d.translation_m.y(), d.translation_m.z(), d.rotation_rad.x(),
              d.rotation_rad.y(), d.rotation_rad.z()}}};
  if (sample.handle.has_gripper) line["g"] = sample.handle.gripper_opening;
  if (sample.handle.pedal && sample.handle.indexing) line["index"] = true;
  return line.dump();
}

absl::StatusOr<RecordedSample> SampleFromJsonLine(const std::string& text) {
  const json line = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (line.is_discarded() || !line.is_object()) {
    return absl::InvalidArgumentError("not a JSON object");
  }
  RecordedSample sample;
  const auto t = line.find("t_s");
  const auto pedal = line.find("pedal");
  const auto d = line.find("d");
  if (t == line.end() || !t->is_number() || pedal == line.end() || !pedal->is_boolean() ||
      d == line.end() || !d->is_array() || d->size() != 6) {
    return absl::InvalidArgumentError(
        "a sample needs t_s (number), pedal (bool) and d (6 numbers)");
  }
  sample.t_s = t->get<double>();
  sample.handle.pedal = pedal->get<bool>();
  double values[6];
  for (size_t i = 0; i < 6; ++i) {
    if (!(*d)[i].is_number()) return absl::InvalidArgumentError("d must hold 6 numbers");
    values[i] = (*d)[i].get<double>();
    if (!std::isfinite(values[i])) return absl::InvalidArgumentError("d is not finite");
  }
  if (!std::isfinite(sample.t_s)) return absl::InvalidArgumentError("t_s is not finite");
  sample.handle.displacement.translation_m = Eigen::Vector3d(values[0], values[1], values[2]);
  sample.handle.displacement.rotation_rad = Eigen::Vector3d(values[3], values[4], values[5]);
  if (const auto arm = line.find("arm"); arm != line.end() && arm->is_string()) {
    sample.arm_id = arm->get<std::string>();
  }
  if (const auto g = line.find("g"); g != line.end() && g->is_number()) {
    sample.handle.has_gripper = true;
    sample.handle.gripper_opening = g->get<double>();
  }
  if (const auto index = line.find("index"); index != line.end() && index->is_boolean()) {
    sample.handle.indexing = sample.handle.pedal && index->get<bool>();
  }
  return sample;
}

absl::StatusOr<std::unique_ptr<InputRecorder>> InputRecorder::Create(const std::string& path,
                                                                     const std::string& source) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) return absl::UnavailableError(absl::StrCat("cannot write ", path));
  out << json{{"drc_input", 1}, {"source", source}}.dump() << "\n";
  out.flush();
  return std::unique_ptr<InputRecorder>(new InputRecorder(std::move(out)));
}

absl::Status InputRecorder::Record(const RecordedSample& sample) {
  const bool released = !sample.handle.pedal;
  // Nothing happens between identical released samples; one a second keeps the length.
  if (released && last_released_ && sample.arm_id == last_arm_ &&
      sample.t_s - last_written_t_s_ < 1.0) {
    return absl::OkStatus();
  }
  last_written_t_s_ = sample.t_s;
  out_ << SampleToJsonLine(sample) << "\n";
  ++written_;
  const bool pedal_changed = sample.handle.pedal != last_pedal_;
  last_released_ = released;
  last_pedal_ = sample.handle.pedal;
  last_arm_ = sample.arm_id;
  if (pedal_changed || sample.t_s - last_flush_t_s_ >= 1.0) {
    last_flush_t_s_ = sample.t_s;
    return Flush();
  }
  return out_ ? absl::OkStatus() : absl::UnavailableError("writing the input recording failed");
}

absl::Status InputRecorder::Flush() {
  out_.flush();
  return out_ ? absl::OkStatus() : absl::UnavailableError("writing the input recording failed");
}

absl::StatusOr<std::unique_ptr<ReplaySource>> ReplaySource::Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read ", path));
  std::vector<RecordedSample> samples;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    if (number == 1 && line.find("\"drc_input\"") != std::string::npos) continue;
    absl::StatusOr<RecordedSample> sample = SampleFromJsonLine(line);
    if (!sample.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, " line ", number, ": ", sample.status().message()));
    }
    if (!samples.empty() && sample->t_s < samples.back().t_s) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, " line ", number, ": time goes backwards"));
    }
    samples.push_back(*std::move(sample));
  }
  std::unique_ptr<ReplaySource> source = FromSamples(std::move(samples));
  source->path_ = path;
  return source;
}

std::unique_ptr<ReplaySource> ReplaySource::FromSamples(std::vector<RecordedSample> samples) {
  return std::unique_ptr<ReplaySource>(new ReplaySource(std::move(samples)));
}

void ReplaySource::SetOrigin(int64_t origin_wall_ns) {
  has_origin_ = true;
  origin_ns_ = origin_wall_ns;
  next_ = 0;
}

absl::StatusOr<HandleState> ReplaySource::Poll(int64_t wall_ns) {
  if (!has_origin_) return HandleState();
  const double t_s = (wall_ns - origin_ns_) * 1e-9;
  bool passed_a_release = false;
  bool passed_an_index = false;
  while (next_ < samples_.size() && samples_[next_].t_s <= t_s) {
    ++next_;
    if (!samples_[next_ - 1].handle.pedal) {
      gate_closed_ = false;
      passed_a_release = true;
    }
    passed_an_index = passed_an_index || samples_[next_ - 1].handle.indexing;
  }
  if (next_ == samples_.size() && !samples_.empty() && t_s > samples_.back().t_s) {
    // The recorder writes an unchanged released handle once a second, so the recording lasts
    // until a second after its last sample.
    if (t_s > samples_.back().t_s + 1.0) return absl::OutOfRangeError("the replay has ended");
  }
  if (next_ == 0 || gate_closed_) {
    last_pedal_ = false;
    return HandleState();
  }
  const HandleState& in_force = samples_[next_ - 1].handle;
  if (passed_a_release && in_force.pedal && last_pedal_) {
    // A late poll stepped over a release: send it first, the press on the next poll.
    last_pedal_ = false;
    return HandleState();
  }
  last_pedal_ = in_force.pedal;
  if (passed_an_index && in_force.pedal && !in_force.indexing) {
    // A late poll stepped over a re-grip: send it first (the arm holds for it), the new
    // clutch's displacement on the next poll. Read as the old clutch's, it would undo it.
    HandleState regrip = in_force;
    regrip.indexing = true;
    regrip.displacement = core::Offset::Zero();
    return regrip;
  }
  return in_force;
}

void ReplaySource::ForceRelease() {
  if (next_ > 0 && samples_[next_ - 1].handle.pedal) gate_closed_ = true;
}

std::string ReplaySource::TargetArm() const {
  if (next_ > 0) return samples_[next_ - 1].arm_id;
  return samples_.empty() ? "" : samples_.front().arm_id;
}

std::string ReplaySource::Describe() const {
  return absl::StrCat("replay ", path_.empty() ? "(in memory)" : path_, " (", samples_.size(),
                      " samples, ", absl::StrFormat("%.1f", duration_s()), " s)");
}

}  // namespace drc::console
