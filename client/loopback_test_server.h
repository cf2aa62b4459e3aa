#ifndef DRC_CLIENT_LOOPBACK_TEST_SERVER_H_
#define DRC_CLIENT_LOOPBACK_TEST_SERVER_H_

// For tests of the client library and its users: fake services served on 127.0.0.1 at a free
// port, plaintext, shut down when the object is destroyed.

#include <grpcpp/grpcpp.h>

#include <initializer_list>
#include <memory>
#include <string>

#include "client/server_client.h"

namespace drc::client {

class LoopbackTestServer {
 public:
  // The services must outlive this object. started() is false when no port could be bound.
  explicit LoopbackTestServer(std::initializer_list<grpc::Service*> services) {
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port_);
    for (grpc::Service* service : services) builder.RegisterService(service);
    server_ = builder.BuildAndStart();
  }
  ~LoopbackTestServer() {
    if (server_) server_->Shutdown();
  }
  LoopbackTestServer(const LoopbackTestServer&) = delete;
  LoopbackTestServer& operator=(const LoopbackTestServer&) = delete;

  bool started() const { return server_ != nullptr && port_ != 0; }
  // Connection options for a client of this server with `token`.
  ConnectionOptions Options(const std::string& token) const {
    ConnectionOptions options;
    options.server = "127.0.0.1:" + std::to_string(port_);
    options.token = token;
    return options;
  }

 private:
  int port_ = 0;
  std::unique_ptr<grpc::Server> server_;
};

}  // namespace drc::client

#endif  // DRC_CLIENT_LOOPBACK_TEST_SERVER_H_
