#ifndef DRC_OPERATOR_CONSOLE_INPUT_ENCODER_H_
#define DRC_OPERATOR_CONSOLE_INPUT_ENCODER_H_

// Turns the handle into the OperatorInput messages the console sends, and decides when.
//
// While the pedal is held a sample goes out at every tick (the session ticks at 50 Hz or more,
// because the arm treats input older than 100 ms as a released pedal) and at once on every
// device event (rate-capped at min_interval_ns). When the pedal comes up, release_repeats
// released samples go out on the following calls, so one lost message cannot leave the pedal
// down; while released nothing is sent. When the target arm changes with the pedal held, the
// old arm first gets a released sample.
//
// Thread-safety: none (the session's input loop owns it).

#include <cstdint>
#include <string>
#include <vector>

#include "drc/v1/arm_link.pb.h"
#include "operator_console/input_source.h"

namespace drc::console {

struct SendParams {
  // Method, decay rate and motion scale in force for the sample; UNSPECIFIED / 0 keep the arm's.
  v1::CorrectionMethod method = v1::CORRECTION_METHOD_UNSPECIFIED;
  double decay_rate = 0.0;
  double motion_scale = 0.0;
};

class InputEncoder {
 public:
  struct Config {
    int release_repeats = 3;
    int64_t min_interval_ns = 2'000'000;
  };
  InputEncoder() = default;
  explicit InputEncoder(Config config) : config_(config) {}

  // `tick`: a steady-rate tick (held samples always go out); otherwise a device event (held
  // samples go out unless the previous one left less than min_interval_ns ago).
  std::vector<v1::OperatorInput> Encode(const std::string& arm_id, const HandleState& handle,
                                        const SendParams& params, int64_t wall_ns, bool tick);

  // Lockstep (arm_link.proto, "Clocks"): the one sample answering step `clock_step` of a
  // lockstep arm, with the pedal and handle as given (a released pedal answers "nothing").
  // Leaves the held/release bookkeeping of Encode alone: every step gets its own answer.
  v1::OperatorInput Answer(const std::string& arm_id, const HandleState& handle,
                           const SendParams& params, uint64_t clock_step, int64_t wall_ns);

  // The same answer sent again (it was lost: the arm still waits on its step) with the next
  // sequence number: the server drops a sample not newer than the last it took from this
  // console, so a copy under the old number would never arrive.
  v1::OperatorInput Resend(const v1::OperatorInput& answer, int64_t wall_ns);

  // Forget the pedal (the stream was lost: the server has released it already).
  void Reset();

  uint64_t last_seq() const { return seq_; }

 private:
  v1::OperatorInput Make(const std::string& arm_id, const HandleState& handle,
                         const SendParams& params, int64_t wall_ns);

  Config config_;
  uint64_t seq_ = 0;
  std::string held_arm_;
  bool held_ = false;
  int releases_left_ = 0;
  std::string release_arm_;
  int64_t last_sent_ns_ = 0;
};

}  // namespace drc::console

#endif  // DRC_OPERATOR_CONSOLE_INPUT_ENCODER_H_
