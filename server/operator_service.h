#ifndef DRC_SERVER_OPERATOR_SERVICE_H_
#define DRC_SERVER_OPERATOR_SERVICE_H_

// drc.v1.Operator (callback API): the console's live stream (inputs in, ArmsView out at ~20 Hz,
// one view slot so a slow console skips views), ListArms, SetArmParameters and CommandArm.

#include "drc/v1/operator.grpc.pb.h"
#include "server/service_deps.h"

namespace drc::server {

class OperatorService final : public v1::Operator::CallbackService {
 public:
  explicit OperatorService(ServiceDeps deps) : deps_(std::move(deps)) {}
  grpc::ServerBidiReactor<v1::ConsoleToServer, v1::ArmsView>* Operate(
      grpc::CallbackServerContext* context) override;
  grpc::ServerUnaryReactor* ListArms(grpc::CallbackServerContext* context,
                                     const v1::ListArmsRequest* request,
                                     v1::ListArmsResponse* response) override;
  grpc::ServerUnaryReactor* SetArmParameters(grpc::CallbackServerContext* context,
                                             const v1::ArmParameters* request,
                                             v1::ArmParameters* response) override;
  grpc::ServerUnaryReactor* CommandArm(grpc::CallbackServerContext* context,
                                       const v1::CommandArmRequest* request,
                                       v1::CommandArmResponse* response) override;

 private:
  ServiceDeps deps_;
};

}  // namespace drc::server

#endif  // DRC_SERVER_OPERATOR_SERVICE_H_
