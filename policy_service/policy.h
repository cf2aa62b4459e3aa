#ifndef DRC_POLICY_SERVICE_POLICY_H_
#define DRC_POLICY_SERVICE_POLICY_H_

// The policy interface every arm runs: an observation in, a chunk of future actions out.
//
// A Policy object is immutable once built (weights, normalisation, spec); everything that changes
// during an episode (random state of a sampler, history) lives in a separate PolicyEpisodeState,
// so one loaded policy can serve several episodes and threads at once. Implementations: the
// learned ones in this library (diffusion, mlp) and a sim-only scripted baseline in arm_agent/sim.

#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "core/observation.h"

namespace drc::policy {

// The shapes a policy was built for. The arm refuses a policy whose spec does not match what it
// can provide (feature count) or execute (horizon).
struct PolicySpec {
  // "diffusion", "mlp", "torchscript" (a module trained outside drc, docs/export.md) or
  // "scripted".
  std::string model;
  // Number of image features the policy reads from Observation::image_features.
  int image_feature_count = 0;
  // Steps per predicted chunk (16 in the paper) and the action size (7: pose + gripper).
  int prediction_horizon = 16;
  int action_dim = 7;
};

// Per-episode mutable state of a policy. Not thread-safe: one episode, one thread at a time.
class PolicyEpisodeState {
 public:
  virtual ~PolicyEpisodeState() = default;
};

// Thread-safety: all methods are const and safe to call concurrently, each caller with its own
// PolicyEpisodeState.
class Policy {
 public:
  virtual ~Policy() = default;

  virtual const PolicySpec& spec() const = 0;
  // The version the policy was stored under ("" for a policy that was never stored).
  virtual const std::string& version() const = 0;

  // Fresh state for a new episode; `seed` makes stochastic policies repeatable.
  virtual std::unique_ptr<PolicyEpisodeState> NewEpisode(uint64_t seed) const = 0;

  // Predicts spec().prediction_horizon actions starting at the observation's step. Errors:
  // INVALID_ARGUMENT when the observation does not fit the spec; INTERNAL when inference fails.
  virtual absl::StatusOr<core::ActionChunk> Infer(const core::Observation& observation,
                                                  PolicyEpisodeState& state) const = 0;
};

}  // namespace drc::policy

#endif  // DRC_POLICY_SERVICE_POLICY_H_
