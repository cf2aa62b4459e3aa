// policy_sensitivity: how far a stored policy's targets move when the pose it observes moves.
//
// A DRC offset is added to the policy's targets and moves the arm, so the policy's next
// observation carries the offset too. A policy whose targets ignore its observed pose
// (gain 0: it aims at where the object is) takes the offset once; one whose targets follow the
// observed pose (gain 1: "from here, a little further") re-adds it at every chunk, so a held
// offset becomes a velocity and a decaying one overshoots. This prints that gain per axis,
// measured on the observations of stored episodes: both frames the policy sees are shifted by
// ±1 cm along one axis and the mean shift of the predicted chunk along that axis is divided
// by 2 cm.
//
//   policy_sensitivity --db out/experiment/drc.db --policy v1 --label harvest-r0-eval-raspberry
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "bench/policy_service/stored_policy.h"

namespace {

using drc::bench::ToObservation;

// Mean position of the chunk predicted from (history, current), both shifted by `shift`.
Eigen::Vector3d MeanTarget(const drc::policy::Policy& policy, drc::core::Observation history,
                           drc::core::Observation current, const Eigen::Vector3d& shift,
                           uint64_t seed) {
  history.gripper_pose.translation_m += shift;
  current.gripper_pose.translation_m += shift;
  std::unique_ptr<drc::policy::PolicyEpisodeState> state = policy.NewEpisode(seed);
  if (!policy.Infer(history, *state).ok()) return Eigen::Vector3d::Constant(NAN);
  absl::StatusOr<drc::core::ActionChunk> chunk = policy.Infer(current, *state);
  if (!chunk.ok()) return Eigen::Vector3d::Constant(NAN);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < chunk->length; ++i) sum += chunk->actions[i].pose.translation_m;
  return sum / chunk->length;
}

}  // namespace

int main(int argc, char** argv) {
  std::string db, version, label;
  int max_samples = 200;
  int lag = 8;
  CLI::App app{"How much a stored policy's targets follow its observed pose (see the source)."};
  app.add_option("--db", db, "drc-server database")->required();
  app.add_option("--policy", version, "policy version, e.g. v1")->required();
  app.add_option("--label", label, "episodes whose observations to use")->required();
  app.add_option("--samples", max_samples)->capture_default_str();
  app.add_option("--history-lag", lag, "steps between the two frames")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  absl::StatusOr<drc::bench::StoredPolicy> stored =
      drc::bench::OpenStoredPolicy(db, version, label);
  if (!stored.ok()) return std::fprintf(stderr, "%s\n", stored.status().ToString().c_str()), 1;
  const drc::policy::Policy& policy = *stored->policy;
  const std::vector<drc::storage::EpisodeRow>& episodes = stored->episodes;

  Eigen::Matrix3d gain = Eigen::Matrix3d::Zero();  // gain(axis of shift, axis of response)
  int samples = 0;
  const int per_episode = std::max(1, max_samples / static_cast<int>(episodes.size()));
  for (const drc::storage::EpisodeRow& episode : episodes) {
    absl::StatusOr<std::vector<drc::storage::StepRow>> steps =
        stored->store->ReadSteps(episode.start.episode_id, -1, 100000, false);
    if (!steps.ok() || static_cast<int>(steps->size()) <= lag) continue;
    const int stride = std::max(1, static_cast<int>(steps->size() - lag) / per_episode);
    for (size_t t = lag; t < steps->size() && samples < max_samples; t += stride) {
      const drc::core::Observation history = ToObservation((*steps)[t - lag]);
      const drc::core::Observation current = ToObservation((*steps)[t]);
      for (int axis = 0; axis < 3; ++axis) {
        const Eigen::Vector3d shift = 0.01 * Eigen::Vector3d::Unit(axis);
        const Eigen::Vector3d response = (MeanTarget(policy, history, current, shift, t) -
                                          MeanTarget(policy, history, current, -shift, t)) /
                                         0.02;
        gain.row(axis) += response.transpose();
      }
      ++samples;
    }
  }
  if (samples == 0) return std::fprintf(stderr, "no usable steps\n"), 1;
  gain /= samples;
  std::printf("policy %s (%s), %d observations of '%s'\n", version.c_str(),
              stored->row.model.c_str(), samples, label.c_str());
  std::printf("target shift per metre of observed-pose shift (rows: shifted axis; cols: x y z)\n");
  const char* axes = "xyz";
  for (int axis = 0; axis < 3; ++axis) {
    std::printf("  %c: %+.3f %+.3f %+.3f\n", axes[axis], gain(axis, 0), gain(axis, 1),
                gain(axis, 2));
  }
  std::printf("diagonal mean %.3f (0: aims at the object; 1: follows its own pose)\n",
              gain.trace() / 3.0);
  return 0;
}
