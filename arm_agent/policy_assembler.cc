#include "arm_agent/policy_assembler.h"

#include "common/sha256.h"
#include "policy_service/artifact.h"

namespace drc::arm {

absl::StatusOr<std::optional<AssembledPolicy>> PolicyAssembler::Add(
    const drc::v1::PolicyChunk& chunk) {
  if (chunk.offset() == 0) {
    if (chunk.total_bytes() == 0 || chunk.total_bytes() > kMaxArtifactBytes) {
      active_ = false;
      return absl::InvalidArgumentError("policy " + chunk.version() + ": size " +
                                        std::to_string(chunk.total_bytes()) + " out of range");
    }
    version_ = chunk.version();
    sha256_hex_ = chunk.sha256_hex();
    total_bytes_ = chunk.total_bytes();
    bytes_.clear();
    bytes_.reserve(total_bytes_);
    active_ = true;
  }
  if (!active_ || chunk.version() != version_ || chunk.offset() != bytes_.size() ||
      bytes_.size() + chunk.data().size() > total_bytes_) {
    active_ = false;
    return absl::InvalidArgumentError("policy " + chunk.version() + ": chunk at offset " +
                                      std::to_string(chunk.offset()) + " is out of order");
  }
  bytes_.append(chunk.data());
  if (bytes_.size() < total_bytes_) return std::optional<AssembledPolicy>();
  active_ = false;
  const std::string actual = common::Sha256Hex(bytes_);
  if (actual != sha256_hex_) {
    return absl::DataLossError("policy " + version_ + ": sha256 " + actual +
                               " does not match the announced " + sha256_hex_);
  }
  return std::optional<AssembledPolicy>(AssembledPolicy{version_, std::move(bytes_)});
}

}  // namespace drc::arm
