// policy_replay: a stored policy's prediction beside the executed action, step by step, on the
// observations of stored episodes.
//
// Imitation learning fits the executed actions (a'_t) of the training episodes; whether the
// learned policy reproduces them where they were recorded tells a policy that cannot fit its
// labels (the same prediction error on its own training episodes) from one that meets states
// its data never showed. For every step t of each episode labelled `--label` (t at least
// `--history-lag`, the two frames the policy reads), this infers one chunk from the recorded
// observations at t - lag and t (a fresh sampler state seeded with t, so a run repeats) and
// prints one tab-separated line:
//
//   episode step segment  gripper x y z  executed x y z  predicted x y z
//
// (metres; predicted = the chunk's first target, the one executed at step t). With --as-arm N
// it instead infers one chunk every N steps from step 0 with one sampler state seeded with the
// episode's seed, as an arm runs the policy, and prints chunk[t mod N]: that reproduces the
// arm's chunks exactly until its first cross-fade (drc-arm --chunk-blend-steps). The analysis
// is left to the reader (docs/results/issue11/thirteenth-pass/fit.py is one).
//
//   policy_replay --db out/experiment/drc.db --policy v1 --label wipe-demo > v1-demo.tsv
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "bench/policy_service/stored_policy.h"

using drc::bench::ToObservation;

int main(int argc, char** argv) {
  std::string db, version, label;
  int lag = 8;
  CLI::App app{"A stored policy's predictions beside the executed actions (see the source)."};
  app.add_option("--db", db, "drc-server database")->required();
  app.add_option("--policy", version, "policy version, e.g. v1")->required();
  app.add_option("--label", label, "episodes whose steps to replay")->required();
  app.add_option("--history-lag", lag, "steps between the two frames")->capture_default_str();
  int as_arm = 0;
  app.add_option("--as-arm", as_arm,
                 "instead: one chunk every N steps from step 0 with one sampler state per "
                 "episode, as an arm runs the policy (prints chunk[t mod N])");
  CLI11_PARSE(app, argc, argv);

  absl::StatusOr<drc::bench::StoredPolicy> stored =
      drc::bench::OpenStoredPolicy(db, version, label);
  if (!stored.ok()) return std::fprintf(stderr, "%s\n", stored.status().ToString().c_str()), 1;
  const drc::policy::Policy& policy = *stored->policy;

  int lines = 0;
  for (const drc::storage::EpisodeRow& episode : stored->episodes) {
    absl::StatusOr<std::vector<drc::storage::StepRow>> steps =
        stored->store->ReadSteps(episode.start.episode_id, -1, 100000, false);
    if (!steps.ok()) {
      std::fprintf(stderr, "%s: %s\n", episode.start.episode_id.c_str(),
                   steps.status().ToString().c_str());
      continue;
    }
    std::unique_ptr<drc::policy::PolicyEpisodeState> arm_state =
        policy.NewEpisode(episode.start.seed);
    absl::StatusOr<drc::core::ActionChunk> arm_chunk;
    for (size_t t = as_arm > 0 ? 0 : lag; t < steps->size(); ++t) {
      const drc::storage::StepRow& step = (*steps)[t];
      absl::StatusOr<drc::core::ActionChunk> chunk;
      int k = 0;
      if (as_arm > 0) {
        // One state for the episode and a chunk every `as_arm` steps, as an arm runs it.
        if (t % as_arm == 0) arm_chunk = policy.Infer(ToObservation(step), *arm_state);
        chunk = arm_chunk;
        k = static_cast<int>(t % as_arm);
      } else {
        std::unique_ptr<drc::policy::PolicyEpisodeState> state = policy.NewEpisode(t);
        chunk = policy.Infer(ToObservation((*steps)[t - lag]), *state);
        if (chunk.ok()) chunk = policy.Infer(ToObservation(step), *state);
      }
      if (!chunk.ok()) {
        std::fprintf(stderr, "%s step %zu: %s\n", episode.start.episode_id.c_str(), t,
                     chunk.status().ToString().c_str());
        continue;
      }
      const Eigen::Vector3d& predicted = chunk->actions[k].pose.translation_m;
      const drc::storage::PoseValue& g = step.gripper_pose;
      const drc::storage::PoseValue& e = step.executed_action.pose;
      std::printf("%s\t%lld\t%d\t%.5f\t%.5f\t%.5f\t%.5f\t%.5f\t%.5f\t%.5f\t%.5f\t%.5f\n",
                  episode.start.episode_id.c_str(), static_cast<long long>(step.step_index),
                  static_cast<int>(step.segment), g.x_m, g.y_m, g.z_m, e.x_m, e.y_m, e.z_m,
                  predicted.x(), predicted.y(), predicted.z());
      ++lines;
    }
  }
  std::fprintf(stderr, "policy %s: %d steps of %zu episodes labelled '%s'\n", version.c_str(),
               lines, stored->episodes.size(), label.c_str());
  return lines > 0 ? 0 : 1;
}
