#include "arm_agent/inference_worker.h"

#include <chrono>
#include <utility>

#include "absl/synchronization/mutex.h"
#include "common/log.h"

namespace drc::arm {

PolicyHandover::PolicyHandover(std::shared_ptr<const policy::Policy> initial)
    : active_(std::move(initial)) {
  has_policy_ = active_ != nullptr;
}

void PolicyHandover::Offer(std::shared_ptr<const policy::Policy> policy) {
  {
    absl::MutexLock lock(&mutex_);
    incoming_ = std::move(policy);
  }
  has_policy_ = true;
}

std::shared_ptr<const policy::Policy> PolicyHandover::TakeForInference() {
  absl::MutexLock lock(&mutex_);
  if (incoming_) {
    active_ = std::move(incoming_);
    incoming_ = nullptr;
  }
  return active_;
}

std::shared_ptr<const policy::Policy> PolicyHandover::Newest() const {
  absl::MutexLock lock(&mutex_);
  return incoming_ ? incoming_ : active_;
}

std::shared_ptr<const policy::Policy> PolicyHandover::Active() const {
  absl::MutexLock lock(&mutex_);
  return active_;
}

InferenceResult InferenceRunner::Run(const InferenceRequest& request,
                                     std::shared_ptr<const policy::Policy> now) {
  if (now != policy_) {
    policy_ = std::move(now);
    state_.reset();
  }
  InferenceResult result;
  result.episode_serial = request.episode_serial;
  result.policy = policy_;
  if (!policy_) return result;
  if (!state_ || state_serial_ != request.episode_serial) {
    state_ = policy_->NewEpisode(request.episode_seed);
    state_serial_ = request.episode_serial;
  }
  absl::StatusOr<core::ActionChunk> chunk = policy_->Infer(request.observation, *state_);
  if (chunk.ok()) {
    result.chunk = *chunk;
    result.chunk.first_step = request.step;
    result.ok = true;
  } else {
    common::ComponentLogger("arm")->warn("inference failed: {}", chunk.status().ToString());
  }
  return result;
}

void InferenceWorker::Start() {
  thread_ = std::thread([this] { Loop(); });
}

void InferenceWorker::Stop() {
  stopping_ = true;
  wake_.SignalAll();
  if (thread_.joinable()) thread_.join();
}

bool InferenceWorker::Request(InferenceRequest&& request) {
  if (!requests_.Push(std::move(request))) return false;
  wake_.Signal();
  return true;
}

InferenceResult InferenceWorker::RunHere(const InferenceRequest& request) {
  return runner_.Run(request, policies_->TakeForInference());
}

void InferenceWorker::Loop() {
  while (!stopping_) {
    std::optional<InferenceRequest> request = requests_.Pop();
    if (!request) {
      // A notify can come between the Pop and the wait; the timeout bounds what that costs.
      absl::MutexLock lock(&wait_mutex_);
      wake_.WaitWithTimeout(&wait_mutex_, absl::Milliseconds(2));
      continue;
    }
    InferenceResult result = runner_.Run(*request, policies_->TakeForInference());
    if (!results_.Push(std::move(result))) {
      common::ComponentLogger("arm")->error("inference results mailbox full");
    }
  }
}

}  // namespace drc::arm
