#include "bench/policy_service/stored_policy.h"

#include "absl/status/status.h"
#include "core/status_macros.h"
#include "policy_service/learned_policy.h"

namespace drc::bench {

absl::StatusOr<StoredPolicy> OpenStoredPolicy(const std::string& db, const std::string& version,
                                              const std::string& label) {
  StoredPolicy out;
  storage::StoreOptions options;
  options.path = db;
  DRC_ASSIGN_OR_RETURN(out.store, storage::Store::Open(options));
  DRC_ASSIGN_OR_RETURN(out.row, out.store->GetPolicy(version, true));
  storage::EpisodeFilter filter;
  filter.label = label;
  DRC_ASSIGN_OR_RETURN(out.episodes, out.store->ListEpisodes(filter, 1000, 0));
  if (out.episodes.empty()) return absl::NotFoundError("no episodes labelled " + label);
  DRC_ASSIGN_OR_RETURN(std::vector<storage::StepRow> probe,
                       out.store->ReadSteps(out.episodes.front().start.episode_id, -1, 1, false));
  policy::ExpectedSpec expected;
  expected.image_feature_count =
      probe.empty() ? 0 : static_cast<int>(probe.front().image_features.size());
  DRC_ASSIGN_OR_RETURN(out.policy, policy::LoadPolicy(out.row.artifact, expected));
  return out;
}

core::Observation ToObservation(const storage::StepRow& step) {
  core::Observation obs;
  obs.feature_count = static_cast<int>(step.image_features.size());
  for (int i = 0; i < obs.feature_count && i < core::kMaxImageFeatures; ++i) {
    obs.image_features[i] = step.image_features[i];
  }
  const storage::PoseValue& p = step.gripper_pose;
  obs.gripper_pose.translation_m = Eigen::Vector3d(p.x_m, p.y_m, p.z_m);
  obs.gripper_pose.rotation = Eigen::Quaterniond(p.qw, p.qx, p.qy, p.qz).normalized();
  obs.gripper_opening = step.gripper_opening;
  return obs;
}

}  // namespace drc::bench
