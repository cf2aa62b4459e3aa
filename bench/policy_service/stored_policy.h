// A stored policy and the stored episodes to run it on: what the tools that replay a policy over
// recorded observations (policy_sensitivity, policy_replay) share.
#ifndef DRC_BENCH_POLICY_SERVICE_STORED_POLICY_H_
#define DRC_BENCH_POLICY_SERVICE_STORED_POLICY_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/observation.h"
#include "policy_service/policy.h"
#include "storage/store.h"

namespace drc::bench {

struct StoredPolicy {
  std::unique_ptr<storage::Store> store;
  storage::PolicyRow row;
  std::unique_ptr<policy::Policy> policy;
  // Every episode labelled as asked (at most 1000), in the store's order.
  std::vector<storage::EpisodeRow> episodes;
};

// Opens the drc-server database at `db` (as drc-server does: copy a run's file first to keep it
// untouched), loads policy `version` for the feature count the episodes' steps carry and lists
// the episodes labelled `label`. NOT_FOUND when there is no such policy or episode.
absl::StatusOr<StoredPolicy> OpenStoredPolicy(const std::string& db, const std::string& version,
                                              const std::string& label);

// The observation a policy saw at a recorded step (features, measured pose, opening).
core::Observation ToObservation(const storage::StepRow& step);

}  // namespace drc::bench

#endif  // DRC_BENCH_POLICY_SERVICE_STORED_POLICY_H_
