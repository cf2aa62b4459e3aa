#ifndef DRC_ARM_AGENT_POLICY_ASSEMBLER_H_
#define DRC_ARM_AGENT_POLICY_ASSEMBLER_H_

// Reassembles a policy artifact pushed in PolicyChunks and checks the sha256 of the whole before
// anyone may load it. Chunks of one version arrive in order without gaps; a chunk of a new
// version starts over.

#include <cstdint>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "drc/v1/arm_link.pb.h"

namespace drc::arm {

struct AssembledPolicy {
  std::string version;
  std::string bytes;
};

// Not thread-safe.
class PolicyAssembler {
 public:
  // Largest artifact accepted (a policy for a Raspberry-Pi-class board stays far below).
  static constexpr uint64_t kMaxArtifactBytes = 256ull << 20;

  // nullopt while more chunks are due; the artifact when this chunk completed it; an error when
  // the chunk is out of order, oversized or the checksum does not match (the partial artifact is
  // dropped and the next chunk must start a version at offset 0).
  absl::StatusOr<std::optional<AssembledPolicy>> Add(const drc::v1::PolicyChunk& chunk);

 private:
  std::string version_;
  std::string sha256_hex_;
  uint64_t total_bytes_ = 0;
  std::string bytes_;
  bool active_ = false;
};

}  // namespace drc::arm

#endif  // DRC_ARM_AGENT_POLICY_ASSEMBLER_H_
