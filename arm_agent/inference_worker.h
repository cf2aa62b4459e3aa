#ifndef DRC_ARM_AGENT_INFERENCE_WORKER_H_
#define DRC_ARM_AGENT_INFERENCE_WORKER_H_

// The policy's side of drc-arm: which policy runs (PolicyHandover), running it on one
// observation (InferenceRunner), and the inference thread that does so for the control loop in
// wall mode (InferenceWorker).
//
// How data crosses threads:
//   control loop -> inference   InferenceRequests through an SpscRing (4 deep); the loop has
//                               one request outstanding at a time (per episode), and when the
//                               ring is full it simply asks again at its next step.
//   inference -> control loop   InferenceResults through an SpscRing (4 deep); each carries the
//                               policy that made it, so the loop's records name the policy whose
//                               chunk is executing.
//   policy updater -> inference a verified policy through PolicyHandover (one mutex); inference
//                               swaps it in before its next run, so the new policy's first chunk
//                               takes over at a chunk boundary.
// In lockstep mode the loop runs inference on its own thread (InferenceWorker::RunHere) and
// the inference thread, though started, gets no requests.

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "arm_agent/spsc_ring.h"
#include "core/observation.h"
#include "policy_service/policy.h"

namespace drc::arm {

struct InferenceRequest {
  core::Observation observation;
  // The controller's step the chunk will start at.
  int64_t step = 0;
  // Which episode asks (a result for an earlier episode is dropped), and its policy seed.
  uint64_t episode_serial = 0;
  uint64_t episode_seed = 0;
};

struct InferenceResult {
  // Valid when `ok`; first_step is the request's step.
  core::ActionChunk chunk;
  uint64_t episode_serial = 0;
  // The policy that ran (null when there was none).
  std::shared_ptr<const policy::Policy> policy;
  bool ok = false;
};

// The policy inference uses and the verified one waiting to take over.
// Thread-safety: every method may be called from any thread (one mutex; has_policy() is
// lock-free).
class PolicyHandover {
 public:
  // `initial` may be null (the arm waits for a pushed policy).
  explicit PolicyHandover(std::shared_ptr<const policy::Policy> initial);

  // A verified policy (the policy updater); it takes over at the next TakeForInference().
  void Offer(std::shared_ptr<const policy::Policy> policy);
  // Inference: swaps an offered policy in and returns the policy to run now.
  std::shared_ptr<const policy::Policy> TakeForInference();
  // The policy an episode starting now will run: the offered one, else the active one.
  std::shared_ptr<const policy::Policy> Newest() const;
  // The policy inference runs now.
  std::shared_ptr<const policy::Policy> Active() const;
  // Whether any policy has been given (initially or offered since).
  bool has_policy() const { return has_policy_.load(); }

 private:
  mutable absl::Mutex mutex_;
  std::shared_ptr<const policy::Policy> active_ ABSL_GUARDED_BY(mutex_);
  std::shared_ptr<const policy::Policy> incoming_ ABSL_GUARDED_BY(mutex_);
  std::atomic<bool> has_policy_{false};
};

// Runs the policy on one request, keeping the policy's per-episode state between requests of
// the same episode (a new policy or a new episode starts a fresh state).
// Thread-safety: not thread-safe; one thread uses it (the inference thread or, in lockstep, the
// control loop).
class InferenceRunner {
 public:
  // `now`: the policy to run (null = none: the result is not ok). A failed inference is logged
  // and gives a result that is not ok.
  InferenceResult Run(const InferenceRequest& request, std::shared_ptr<const policy::Policy> now);

 private:
  std::shared_ptr<const policy::Policy> policy_;
  std::unique_ptr<policy::PolicyEpisodeState> state_;
  uint64_t state_serial_ = 0;
};

// The inference thread: pops requests, runs each with the policy PolicyHandover gives it at that
// moment, and pushes the results.
// Thread-safety: Start and Stop from the thread that runs the agent; Request, PopResult and
// RunHere from the control loop's thread only.
class InferenceWorker {
 public:
  // `policies` is borrowed and must outlive the worker.
  explicit InferenceWorker(PolicyHandover* policies) : policies_(policies) {}
  ~InferenceWorker() { Stop(); }

  void Start();
  // Ends the thread after the inference under way (requests still queued are dropped).
  void Stop();

  // Queues a request and wakes the thread; false (nothing queued) when the mailbox is full.
  bool Request(InferenceRequest&& request);
  // The oldest finished result, if any.
  std::optional<InferenceResult> PopResult() { return results_.Pop(); }
  // Lockstep: runs the request on the caller's thread, with the same runner and policy swap.
  // Only for a run that never calls Request (the runner has one user).
  InferenceResult RunHere(const InferenceRequest& request);

 private:
  void Loop();

  PolicyHandover* const policies_;
  InferenceRunner runner_;
  SpscRing<InferenceRequest, 4> requests_;
  SpscRing<InferenceResult, 4> results_;
  absl::Mutex wait_mutex_;
  absl::CondVar wake_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace drc::arm

#endif  // DRC_ARM_AGENT_INFERENCE_WORKER_H_
