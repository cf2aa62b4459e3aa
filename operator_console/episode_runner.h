#ifndef DRC_OPERATOR_CONSOLE_EPISODE_RUNNER_H_
#define DRC_OPERATOR_CONSOLE_EPISODE_RUNNER_H_

// `operate --episodes N`: starts N episodes one after another on each named arm (through
// Operator.CommandArm, EpisodeCommand START) and tells when they have all ended, watching each
// arm's telemetry: a new non-empty episode_id means the START took effect, and another id, or
// the id staying away for three views while the arm holds, means the episode ended.
//
// Pure bookkeeping on the views it is shown (no RPCs): the session sends the commands it asks
// for and reports back. Thread-safety: none (the session's loop owns it).

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "drc/v1/operator.pb.h"

namespace drc::console {

struct EpisodePlan {
  int episodes = 1;
  v1::CorrectionMethod method = v1::CORRECTION_METHOD_DRC;
  // 0 = the arm's current decay rate.
  double decay_rate = 0.0;
  v1::DatasetTag dataset_tag = v1::DATASET_TAG_CORRECTED;
  int round = 0;
  // Episode i (0-based) on an arm uses seed + i.
  uint64_t seed = 1;
  std::string object;
  std::string label;
  // 0 = the task's default.
  double time_limit_s = 0.0;
};

struct EndedEpisode {
  std::string arm_id;
  std::string episode_id;
  uint64_t seed = 0;
  // The arm's last_score when the id went away (the stored summary is authoritative).
  double last_score = -1.0;
  int64_t started_wall_ns = 0;
  int64_t ended_wall_ns = 0;
};

class EpisodeRunner {
 public:
  // `period_s` and `time_scale` are the arms' control period and time scale; they date an
  // episode's start from its telemetry (stamp minus steps run). `lockstep`: the arms run
  // lockstep and every view is taken at a tick (operate's lockstep loop), so an episode has
  // ended as soon as its arm reports no episode (no waiting for the id to stay away).
  EpisodeRunner(EpisodePlan plan, std::vector<std::string> arm_ids, double period_s,
                double time_scale, bool lockstep = false);

  // Feeds a view at wall time `wall_ns`; returns the START commands to send now.
  std::vector<v1::CommandArmRequest> OnView(const v1::ArmsView& view, int64_t wall_ns);
  // The result of sending a START: on an error the runner retries after a second, and gives
  // up on the arm (FAILED_PRECONDITION from Done... see error()) after five failures.
  void CommandResult(const std::string& arm_id, const absl::Status& status, int64_t wall_ns);

  // Every arm has run its episodes (or given up).
  bool Done() const;
  // Episodes that ended since the last call.
  std::vector<EndedEpisode> TakeEnded();
  // Estimated wall time of the first episode's step 0 (for input recording and replay).
  std::optional<int64_t> first_start_wall_ns() const { return first_start_wall_ns_; }
  // The episode running now on `arm_id` (empty when none of ours).
  std::string RunningEpisode(const std::string& arm_id) const;
  // "a1 2/5 running a1-...-2; a2 done" for the screen.
  std::string Progress() const;
  // The first error that made the runner give up on an arm, OK if none.
  const absl::Status& error() const { return error_; }
  const std::vector<std::string>& arm_ids() const { return arm_ids_; }

 private:
  enum class Phase { kIdle, kStarting, kRunning, kFinished };
  struct ArmRun {
    Phase phase = Phase::kIdle;
    int started = 0;
    int ended = 0;
    int failures = 0;
    int64_t retry_after_ns = 0;
    int64_t command_sent_ns = 0;
    bool command_in_flight = false;
    std::string previous_episode_id;
    std::string episode_id;
    int64_t started_wall_ns = 0;
    double last_score = -1.0;
    int empty_views = 0;
  };

  EpisodePlan plan_;
  std::vector<std::string> arm_ids_;
  double period_s_;
  double time_scale_;
  bool lockstep_ = false;
  std::map<std::string, ArmRun> runs_;
  std::vector<EndedEpisode> ended_;
  std::optional<int64_t> first_start_wall_ns_;
  absl::Status error_;
};

}  // namespace drc::console

#endif  // DRC_OPERATOR_CONSOLE_EPISODE_RUNNER_H_
