#ifndef DRC_CORE_CHUNK_EXECUTOR_H_
#define DRC_CORE_CHUNK_EXECUTOR_H_

// Executes a policy's action chunks: a chunk predicts H steps (16), E of them (8) are executed,
// then the next chunk takes over. The next chunk is requested `request_lead_steps` before the
// boundary so inference (on its own thread) never stalls the loop. A chunk that arrives is
// aligned in time: actions meant for steps that have already passed are skipped. When no new
// chunk is there at the boundary, the current one runs on into its remaining predicted steps and
// then holds its last action (reported as starved).
//
// Cross-fade (blend_steps > 0): a new chunk is re-planned from a newer observation, and its first
// actions can lie centimetres from what the chunk it replaces predicted for the same steps (the
// policy re-plans every action_horizon steps). With blending, the first blend_steps actions of a
// chunk that takes over are interpolated from the replaced chunk's predictions for those steps,
// the new chunk's weight rising linearly, (k + 1) / (blend_steps + 1) at its k-th executed action
// (translation and opening linearly, rotation by slerp). Only steps the replaced chunk predicted
// are blended: with the defaults H - E - request_lead_steps = 6 of them. 0 (the default) switches
// at once, as the paper's policy does.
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
  // Actions of a new chunk cross-faded from the replaced chunk's predictions (see above).
  int blend_steps = 0;

  // INVALID_ARGUMENT unless 1 <= action_horizon <= prediction_horizon <= kMaxPredictionHorizon,
  // 0 <= request_lead_steps < action_horizon and 0 <= blend_steps <= prediction_horizon.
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
  // The action the chunk replaced by current_ predicted for `step`, if it predicted that far.
  bool ReplacedPrediction(int64_t step, GripperAction* action) const;

  ChunkConfig config_;
  ActionChunk current_;
  ActionChunk pending_;
  // The chunk current_ took over from (for blending); valid when has_replaced_.
  ActionChunk replaced_;
  bool has_replaced_ = false;
  bool has_current_ = false;
  bool has_pending_ = false;
  bool request_outstanding_ = false;
  // Index into current_ of the next action, and actions executed from current_.
  int index_ = 0;
  int executed_ = 0;
};

}  // namespace drc::core

#endif  // DRC_CORE_CHUNK_EXECUTOR_H_
