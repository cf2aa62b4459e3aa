#ifndef DRC_PROTO_TLS_H_
#define DRC_PROTO_TLS_H_

// gRPC TLS credentials from PEM files, with the same rules in every drc program: no files means
// plaintext (loopback and tests), a certificate always comes with its key, and a file that
// cannot be read is an error naming it, never a silent plaintext or anonymous connection.

#include <grpcpp/security/credentials.h>
#include <grpcpp/security/server_credentials.h>

#include <memory>
#include <string>

#include "absl/status/statusor.h"

namespace drc::tls {

struct ClientFiles {
  // CA the server's certificate must chain to; empty = plaintext.
  std::string ca;
  // This program's certificate and key, for a server that asks for one (mutual TLS).
  std::string cert;
  std::string key;
};

// INVALID_ARGUMENT for a certificate without its key (or the reverse) or either without a CA;
// NOT_FOUND for a file that cannot be read.
absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> ClientCredentials(
    const ClientFiles& files);

struct ServerFiles {
  // This server's certificate and key; both empty = plaintext.
  std::string cert;
  std::string key;
  // CA that clients' certificates must chain to; set = mutual TLS (a client without a valid
  // certificate cannot connect).
  std::string client_ca;
};

// INVALID_ARGUMENT for a certificate without its key (or the reverse), or a client CA without
// them; NOT_FOUND for a file that cannot be read.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentials(
    const ServerFiles& files);

}  // namespace drc::tls

#endif  // DRC_PROTO_TLS_H_
