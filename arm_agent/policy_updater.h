#ifndef DRC_ARM_AGENT_POLICY_UPDATER_H_
#define DRC_ARM_AGENT_POLICY_UPDATER_H_

// A policy pushed by drc-server, from its chunks to the policy inference runs.
//
// On the link's reader thread OnChunk reassembles the artifact and checks its sha256 (cheap).
// A complete artifact goes to a loader thread of the updater's own, because deserialising a
// model can take seconds on a small board and the reader must keep answering pings, or the link
// is cut. The loader loads it with the arm's PolicyLoader (which refuses a policy that does not
// fit the arm), checks that it carries the version it was pushed as, and only then offers it to
// the PolicyHandover (inference swaps it in at its next chunk) and announces its version to the
// link's later hellos. Every push, taken or refused, is acknowledged exactly once, with the
// reason for a refusal; a refused push leaves the running policy as it was.
//
// Loads run one at a time, in push order: a push that completes while the previous one is still
// loading waits for it on the reader thread.

#include <functional>
#include <string>
#include <thread>

#include "absl/status/status.h"
#include "arm_agent/agent.h"
#include "arm_agent/inference_worker.h"
#include "arm_agent/policy_assembler.h"
#include "drc/v1/arm_link.pb.h"

namespace drc::arm {

// Thread-safety: OnChunk from one thread at a time (the link has one reader thread per
// connection, and one connection at a time); Join from the thread that runs the agent, after
// the link has stopped. The hooks are called on the reader thread or the loader thread.
class PolicyUpdater {
 public:
  // `load` may be empty (every push is refused: this arm cannot load learned policies).
  // `policies` is borrowed and must outlive the updater. `announce_version` gives the version a
  // loaded policy carries to the link's later hellos; `acknowledge` sends a PolicyAck.
  PolicyUpdater(PolicyLoader load, PolicyHandover* policies,
                std::function<void(const std::string& version)> announce_version,
                std::function<void(drc::v1::PolicyAck ack)> acknowledge);
  ~PolicyUpdater() { Join(); }

  void OnChunk(const drc::v1::PolicyChunk& chunk);
  // Waits for the load under way, if any.
  void Join();

 private:
  void Load(AssembledPolicy artifact);
  void Finish(const std::string& version, const absl::Status& status);

  const PolicyLoader load_;
  PolicyHandover* const policies_;
  const std::function<void(const std::string&)> announce_version_;
  const std::function<void(drc::v1::PolicyAck)> acknowledge_;
  PolicyAssembler assembler_;
  std::thread loader_;
};

}  // namespace drc::arm

#endif  // DRC_ARM_AGENT_POLICY_UPDATER_H_
