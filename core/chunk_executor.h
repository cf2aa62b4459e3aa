#ifndef DRC_CORE_CHUNK_EXECUTOR_H_
#define DRC_CORE_CHUNK_EXECUTOR_H_

// Executes a policy's action chunks: a chunk predicts H steps (16), E of them (8) are executed,
// then the next chunk takes over. The next chunk is requested `request_lead_steps` before the
// boundary so inference (on its own thread) never stalls the loop. A chunk that arrives is
// aligned in time: actions meant for steps that have already passed are skipped. When no new
// chunk is there at the boundary, the current one runs on into its remaining predicted steps and
// then holds its last action (reported as starved).
//
// The correction offset lives outside this class, so it persists across re-plans.

#include <cstdint>

#include "absl/status/status.h"
#include "core/observation.h"

namespace drc::core {

struct ChunkConfig {
  int prediction_horizon = 16;
  int action_horizon = 8;
  int request_lead_steps = 2;

  // INVALID_ARGUMENT unless 1 <= action_horizon <= prediction_horizon <= kMaxPredictionHorizon
  // and 0 <= request_lead_steps < action_horizon.
  absl::Status Validate() const;
};

struct ChunkStep {
  GripperAction action;
  // False when there was no chunk at all (the caller holds its last target instead).
  bool valid = false;
  // True when the action comes from past the predicted steps (the last action repeated).
  bool starved = false;
  // True when a new chunk took over at this step (the place to swap policies).
  bool boundary = false;
};

// Not thread-safe: owned by the control loop; chunks come in through Offer on that thread.
class ChunkExecutor {
 public:
  explicit ChunkExecutor(const ChunkConfig& config);

  const ChunkConfig& config() const { return config_; }

  // Drops every chunk and outstanding request.
  void Reset();

  // Whether the caller should start an inference now, for the observation of `step`.
  bool WantsRequest() const;
  void MarkRequested() { request_outstanding_ = true; }
  // The request failed; a later step may ask again.
  void CancelRequest() { request_outstanding_ = false; }

  // A chunk produced from the observation of step chunk.first_step. INVALID_ARGUMENT when it is
  // empty or longer than kMaxPredictionHorizon. It takes over at the next boundary (at once when
  // nothing is executing).
  absl::Status Offer(const ActionChunk& chunk);

  // The action for `step` (steps must increase by one per call).
  ChunkStep Next(int64_t step);

  int executed_in_chunk() const { return executed_; }

 private:
  void TakePending(int64_t step);

  ChunkConfig config_;
  ActionChunk current_;
  ActionChunk pending_;
  bool has_current_ = false;
  bool has_pending_ = false;
  bool request_outstanding_ = false;
  // Index into current_ of the next action, and actions executed from current_.
  int index_ = 0;
  int executed_ = 0;
};

}  // namespace drc::core

#endif  // DRC_CORE_CHUNK_EXECUTOR_H_
