#include "arm_agent/policy_updater.h"

#include <memory>
#include <optional>
#include <utility>

#include "absl/status/statusor.h"
#include "common/log.h"
#include "common/scheduling.h"

namespace drc::arm {

PolicyUpdater::PolicyUpdater(PolicyLoader load, PolicyHandover* policies,
                             std::function<void(const std::string& version)> announce_version,
                             std::function<void(drc::v1::PolicyAck ack)> acknowledge)
    : load_(std::move(load)),
      policies_(policies),
      announce_version_(std::move(announce_version)),
      acknowledge_(std::move(acknowledge)) {}

void PolicyUpdater::OnChunk(const drc::v1::PolicyChunk& chunk) {
  absl::StatusOr<std::optional<AssembledPolicy>> assembled = assembler_.Add(chunk);
  if (assembled.ok() && !assembled->has_value()) return;  // more chunks to come
  if (!assembled.ok()) {
    Finish(chunk.version(), assembled.status());
    return;
  }
  Join();  // one load at a time, in push order
  loader_ = std::thread([this, artifact = std::move(**assembled)]() mutable {
    common::UseNormalPriority();  // loading a policy is bulk work (common/scheduling.h)
    Load(std::move(artifact));
  });
}

void PolicyUpdater::Join() {
  if (loader_.joinable()) loader_.join();
}

void PolicyUpdater::Load(AssembledPolicy artifact) {
  absl::StatusOr<std::unique_ptr<policy::Policy>> loaded =
      load_ ? load_(artifact.bytes)
            : absl::StatusOr<std::unique_ptr<policy::Policy>>(
                  absl::UnimplementedError("this arm cannot load learned policies"));
  if (loaded.ok() && (*loaded)->version() != artifact.version) {
    loaded = absl::InvalidArgumentError("artifact carries version '" + (*loaded)->version() +
                                        "', pushed as '" + artifact.version + "'");
  }
  if (loaded.ok()) {
    policies_->Offer(std::shared_ptr<const policy::Policy>(std::move(*loaded)));
    announce_version_(artifact.version);
  }
  Finish(artifact.version, loaded.status());
}

void PolicyUpdater::Finish(const std::string& version, const absl::Status& status) {
  drc::v1::PolicyAck ack;
  ack.set_version(version);
  ack.set_accepted(status.ok());
  if (status.ok()) {
    common::ComponentLogger("arm")->info(
        "policy {} verified; it takes over at the next chunk boundary", version);
  } else {
    ack.set_error(std::string(status.message()));
    common::ComponentLogger("arm")->warn("policy {} refused, keeping the current one: {}", version,
                                         ack.error());
  }
  acknowledge_(std::move(ack));
}

}  // namespace drc::arm
