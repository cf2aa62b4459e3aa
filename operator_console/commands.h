#ifndef DRC_OPERATOR_CONSOLE_COMMANDS_H_
#define DRC_OPERATOR_CONSOLE_COMMANDS_H_

// The commands that drive the learning loop: arms, episodes list|show|stats, train, jobs,
// policies list|deploy|rollback|import (episodes export is in export.h). Each writes a table (or,
// with json, one JSON document) to `out` and returns the call's error, if any; RunCommand turns
// that into the exit code.
//
// Thread-safety: each function is safe to call from any thread (it only reads the client).

#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client/server_client.h"
#include "drc/v1/episodes.pb.h"

namespace drc::console {

// Episode filters as typed on the command line; empty / unset = match everything.
struct EpisodeFilterFlags {
  std::vector<std::string> episode_ids;
  std::string arm;
  std::string task;
  std::string object;
  std::string policy_version;
  std::string method;
  std::string tag;
  std::string label;
  std::optional<int> round;
  std::optional<double> min_score;
  std::optional<double> max_score;
  bool ended_only = false;
};

// INVALID_ARGUMENT for an unknown method or tag, or min_score > max_score.
absl::StatusOr<v1::EpisodeFilter> BuildFilter(const EpisodeFilterFlags& flags);

struct TrainFlags {
  std::string task;
  std::string object;
  // "" = the newest stored policy drc trained (not an imported one); "none" = from scratch.
  std::string base_policy_version;
  std::string model;
  uint32_t epochs = 0;
  uint32_t batch_size = 0;
  double learning_rate = 0.0;
  uint64_t seed = 0;
  bool use_images = false;
  // A named correction selection (proto/convert.h, CorrectionSelectionNamed); "" = the
  // server's default (the intervention steps of every corrected episode).
  std::string corrections;
  // "equal" or "proportional" (proto/convert.h, MixingNamed); "" = the trainer's default (equal).
  std::string mixing;
  // "base" or "gripper" (drc.v1.TrainingConfig.action_frame); "" = the parent's, or base.
  std::string action_frame;
  // Steps before each press kept as context (interventions selections).
  uint32_t context_steps = 0;
  // The policy's own steps among this many before each press are left out of the corrections.
  uint32_t exclude_before_press_steps = 0;
  // The policy's own steps among this many before each press take the press's correction.
  uint32_t relabel_before_press_steps = 0;
  bool deploy_on_success = false;
  // Follow the job until it finishes; a failed or cancelled job is an error (ABORTED).
  bool wait = false;
  // Give up waiting after this long (0 = never): DEADLINE_EXCEEDED.
  double wait_timeout_s = 0.0;
};

absl::Status RunArms(const client::ServerClient& client, bool json, std::ostream& out);
absl::Status RunEpisodesList(const client::ServerClient& client, const EpisodeFilterFlags& filter,
                             size_t limit, bool json, std::ostream& out);
// `outcome`: success, partial, failure, or none (clears the mark).
absl::Status RunEpisodesMark(const client::ServerClient& client, const std::string& episode_id,
                             const std::string& outcome, bool json, std::ostream& out);
absl::Status RunEpisodesShow(const client::ServerClient& client, const std::string& episode_id,
                             bool with_steps, bool include_images, bool json, std::ostream& out);
absl::Status RunEpisodesStats(const client::ServerClient& client, const EpisodeFilterFlags& filter,
                              bool json, std::ostream& out);
// Progress lines while waiting go to `progress` (stderr in the program).
absl::Status RunTrain(const client::ServerClient& client, const TrainFlags& flags, bool json,
                      std::ostream& out, std::ostream& progress);
// One job when job_id is set, else the list (state "" = all).
absl::Status RunJobs(const client::ServerClient& client, const std::string& job_id,
                     const std::string& state, uint32_t limit, bool json, std::ostream& out);
absl::Status RunPoliciesList(const client::ServerClient& client, const std::string& task, bool json,
                             std::ostream& out);
absl::Status RunDeploy(const client::ServerClient& client, const std::string& version,
                       const std::vector<std::string>& arm_ids, bool json, std::ostream& out);
absl::Status RunRollback(const client::ServerClient& client, const std::string& version,
                         const std::vector<std::string>& arm_ids, bool json, std::ostream& out);
// Wraps the TorchScript module at `module_path` with the import spec at `spec_path`
// (policy_service/torchscript_import.h; `task` "" = the spec's), checks it as an arm will, and
// registers it on the server as a new version. Nothing reaches the server when the check fails.
absl::Status RunPoliciesImport(const client::ServerClient& client, const std::string& module_path,
                               const std::string& spec_path, const std::string& task, bool json,
                               std::ostream& out);

// Makes a client for `connection`, runs `command` with it, prints an error as
// "error: CODE_NAME: message" to `err`. Returns 0 on success, 1 on any error.
int RunCommand(const client::ConnectionOptions& connection,
               const std::function<absl::Status(const client::ServerClient&)>& command,
               std::ostream& err);

}  // namespace drc::console

#endif  // DRC_OPERATOR_CONSOLE_COMMANDS_H_
