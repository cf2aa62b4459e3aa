#ifndef DRC_POLICY_SERVICE_LEARNED_POLICY_H_
#define DRC_POLICY_SERVICE_LEARNED_POLICY_H_

// Loading a learned policy (diffusion or mlp) from artifact bytes. This is the only way an arm
// gets a learned Policy: everything is verified before a Policy exists, so a refused artifact
// leaves the caller's current policy untouched.

#include <memory>
#include <string_view>

#include "absl/status/statusor.h"
#include "policy_service/artifact.h"
#include "policy_service/policy.h"

namespace drc::policy {

// Verifies the container and payload checksums (DATA_LOSS), the metadata (INVALID_ARGUMENT), the
// spec against `expected` (FAILED_PRECONDITION) and that the weights fit the network the
// metadata describes (DATA_LOSS), then builds the policy. Thread-safe; the returned policy is
// immutable and its Infer may run on several threads at once, each with its own episode state.
//
// Inference is deterministic for a given episode seed and sequence of observations: the
// diffusion sampler (DDIM, eta = 0) draws its only noise from the episode state's own generator.
// Infer leaves ActionChunk::first_step at 0; the caller, who knows the step index, sets it.
// Infer allocates (torch tensors): run it off the real-time thread.
absl::StatusOr<std::unique_ptr<Policy>> LoadPolicy(std::string_view artifact_bytes,
                                                   const ExpectedSpec& expected);

}  // namespace drc::policy

#endif  // DRC_POLICY_SERVICE_LEARNED_POLICY_H_
