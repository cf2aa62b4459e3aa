#ifndef DRC_ARM_AGENT_ARM_APP_H_
#define DRC_ARM_AGENT_ARM_APP_H_

// drc-arm as a program: its options (one struct, defaults and validation in one place) and the
// function main() calls.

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
};

// Checks everything a person can get wrong on the command line; INVALID_ARGUMENT says what.
absl::Status ValidateOptions(const ArmOptions& options);

// Builds the backend, policy, spool and link from the options and runs the agent until SIGINT /
// SIGTERM (or until --episodes are done). Returns the process exit code.
int RunArm(const ArmOptions& options);

}  // namespace drc::arm

#endif  // DRC_ARM_AGENT_ARM_APP_H_
