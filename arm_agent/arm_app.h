#ifndef DRC_ARM_AGENT_ARM_APP_H_
#define DRC_ARM_AGENT_ARM_APP_H_

// drc-arm as a program: its options (one struct, defaults and validation in one place) and the
// function main() calls.

#include <ostream>
#include <string>

#include "absl/status/status.h"
#include "arm_agent/agent.h"
#include "arm_agent/server_link.h"

namespace drc::arm {

struct ArmOptions {
  AgentConfig agent;
  LinkConfig link;
  std::string backend = "sim";
  // "scripted" (sim-only baseline), "none" (wait for a pushed policy), or an artifact file.
  std::string policy = "scripted";
  std::string spool_path;
  std::string record_video_dir;
  std::string method = "drc";
  std::string dataset_tag = "evaluation";
  std::string log_level = "info";
  // Whether the workspace limits were given on the command line (else the backend's box is used).
  bool workspace_overridden = false;
  // Sim only: the rail's per-episode settle as a multiple of the documented one
  // (docs/simulation.md; 0 = none, 1 = the paper's ~10 mm, 2 = twice that).
  double sim_settle_scale = 1.0;
  // Print the spool's quarantined steps and episode events (the ones the server rejected for
  // good) and exit,
  // instead of running the arm; needs only the spool's path (or the arm id, for the default).
  bool list_quarantine = false;
};

// Checks everything a person can get wrong on the command line; INVALID_ARGUMENT says what.
absl::Status ValidateOptions(const ArmOptions& options);

// Builds the backend, policy, spool and link from the options and runs the agent until SIGINT /
// SIGTERM (or until --episodes are done); with list_quarantine, lists the quarantine instead.
// Returns the process exit code.
int RunArm(const ArmOptions& options);

// Writes one line per quarantined item of the spool at `spool_path` to `out`: episode id, step
// index (or `start` / `end` for an episode event), when it was quarantined (UTC) and the
// server's reason, tab-separated, oldest first.
// Returns the exit code: 0 (also for an empty quarantine), 1 when there is no spool there or it
// cannot be read (said on `err`).
int ListQuarantine(const std::string& spool_path, std::ostream& out, std::ostream& err);

}  // namespace drc::arm

#endif  // DRC_ARM_AGENT_ARM_APP_H_
