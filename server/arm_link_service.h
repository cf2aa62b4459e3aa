#ifndef DRC_SERVER_ARM_LINK_SERVICE_H_
#define DRC_SERVER_ARM_LINK_SERVICE_H_

// drc.v1.ArmLink: one bidirectional stream per arm (callback API). Each stream is a reactor that
// registers the arm with the Hub, ingests steps and episode events through the store's writer
// (acknowledging them only once committed, and naming the steps refused for good in the ack's
// `rejected`, validation failures and store refusals alike), relays telemetry, pongs and policy
// acks, and writes what the hub queues for the arm: urgent messages (operator input, acks, pings,
// commands) before bulk ones (policy chunks), one write in flight at a time.

#include "drc/v1/arm_link.grpc.pb.h"
#include "server/service_deps.h"

namespace drc::server {

class ArmLinkService final : public v1::ArmLink::CallbackService {
 public:
  explicit ArmLinkService(ServiceDeps deps) : deps_(std::move(deps)) {}
  grpc::ServerBidiReactor<v1::ArmToServer, v1::ServerToArm>* Connect(
      grpc::CallbackServerContext* context) override;

 private:
  ServiceDeps deps_;
};

}  // namespace drc::server

#endif  // DRC_SERVER_ARM_LINK_SERVICE_H_
