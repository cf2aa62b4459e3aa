#ifndef DRC_ARM_AGENT_COUNTING_POLICY_FOR_TEST_H_
#define DRC_ARM_AGENT_COUNTING_POLICY_FOR_TEST_H_

// A test policy: it counts the episodes started on it, and each inference returns a chunk whose
// length is the number of inferences run in that episode so far. Unlike a real Policy it is not
// thread-safe (it counts in place): for tests that call it from one thread.

#include <memory>
#include <string>
#include <utility>

#include "policy_service/policy.h"

namespace drc::arm {

class CountingPolicy : public policy::Policy {
 public:
  explicit CountingPolicy(std::string version) : version_(std::move(version)) {}

  const policy::PolicySpec& spec() const override { return spec_; }
  const std::string& version() const override { return version_; }
  std::unique_ptr<policy::PolicyEpisodeState> NewEpisode(uint64_t) const override {
    ++episodes_started;
    return std::make_unique<State>();
  }
  absl::StatusOr<core::ActionChunk> Infer(const core::Observation&,
                                          policy::PolicyEpisodeState& state) const override {
    core::ActionChunk chunk;
    chunk.length = ++static_cast<State&>(state).inferences;
    return chunk;
  }

  mutable int episodes_started = 0;

 private:
  struct State : policy::PolicyEpisodeState {
    int inferences = 0;
  };
  policy::PolicySpec spec_;
  std::string version_;
};

}  // namespace drc::arm

#endif  // DRC_ARM_AGENT_COUNTING_POLICY_FOR_TEST_H_
