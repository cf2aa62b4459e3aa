#ifndef DRC_OPERATOR_CONSOLE_INPUT_RECORD_H_
#define DRC_OPERATOR_CONSOLE_INPUT_RECORD_H_

// Recorded operator input: `--record-input FILE` writes the stream any source produced, and
// `--input replay:FILE` plays it back with its timing.
//
// The file is JSON lines. The first line is a header {"drc_input": 1, "source": "..."}; each
// further line is one sample:
//   {"t_s": 1.250, "arm": "a1", "pedal": true, "d": [dx, dy, dz, rx, ry, rz], "g": 0.0}
// t_s is seconds since the recording's origin (the start of the first episode the console
// started, or the session's start); d is the handle displacement since pedal down (metres,
// radians; since the indexing button was let go if it was pressed meanwhile); "g" (the gripper
// opening) is present only when the operator commands the gripper, and "index": true only while
// the operator re-grips the handle with the pedal held (HandleState::indexing).

#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "operator_console/input_source.h"

namespace drc::console {

struct RecordedSample {
  double t_s = 0.0;
  std::string arm_id;
  HandleState handle;
};

// One sample as a JSON line (no newline), and back. INVALID_ARGUMENT for a malformed line.
std::string SampleToJsonLine(const RecordedSample& sample);
absl::StatusOr<RecordedSample> SampleFromJsonLine(const std::string& line);

// Thread-safety: none (one thread).
class InputRecorder {
 public:
  // Creates (truncates) the file and writes the header. UNAVAILABLE if it cannot be written.
  static absl::StatusOr<std::unique_ptr<InputRecorder>> Create(const std::string& path,
                                                               const std::string& source);

  // Appends a sample. Consecutive identical released samples are written once a second
  // (nothing happens between them). Flushed at every pedal change and every second.
  absl::Status Record(const RecordedSample& sample);
  absl::Status Flush();
  int64_t samples_written() const { return written_; }

 private:
  InputRecorder(std::ofstream out) : out_(std::move(out)) {}
  std::ofstream out_;
  int64_t written_ = 0;
  bool last_released_ = false;
  bool last_pedal_ = false;
  std::string last_arm_;
  double last_flush_t_s_ = 0.0;
  double last_written_t_s_ = 0.0;
};

// Plays a recording back. Until SetOrigin is called the handle is released; then the sample in
// force at (wall_ns - origin) is returned, except that a release is never skipped: when a poll
// comes late, past a release and the next press, it returns the release and the next poll the
// press (each press's displacement counts from its own pedal-down, so a lost release would
// join two presses into one). Poll returns OUT_OF_RANGE (and a released handle is what the
// session sends) a second after the last sample.
class ReplaySource final : public InputSource {
 public:
  // Reads the whole file. NOT_FOUND if it cannot be opened, INVALID_ARGUMENT for a bad line
  // (with its number) or a file whose times go backwards.
  static absl::StatusOr<std::unique_ptr<ReplaySource>> Load(const std::string& path);
  static std::unique_ptr<ReplaySource> FromSamples(std::vector<RecordedSample> samples);

  // The wall-clock time (ns) that t_s = 0 of the recording corresponds to.
  void SetOrigin(int64_t origin_wall_ns);
  bool has_origin() const { return has_origin_; }

  absl::StatusOr<HandleState> Poll(int64_t wall_ns) override;
  void ForceRelease() override;
  std::string TargetArm() const override;
  std::string Describe() const override;

  const std::vector<RecordedSample>& samples() const { return samples_; }
  // Seconds from the origin to the last sample.
  double duration_s() const { return samples_.empty() ? 0.0 : samples_.back().t_s; }

 private:
  explicit ReplaySource(std::vector<RecordedSample> samples) : samples_(std::move(samples)) {}

  std::vector<RecordedSample> samples_;
  std::string path_;
  bool has_origin_ = false;
  int64_t origin_ns_ = 0;
  // Index of the next sample not yet in force.
  size_t next_ = 0;
  // Pedal held in the recording is ignored until the recording releases it (ForceRelease).
  bool gate_closed_ = false;
  // The pedal of the last state Poll returned.
  bool last_pedal_ = false;
};

}  // namespace drc::console

#endif  // DRC_OPERATOR_CONSOLE_INPUT_RECORD_H_
