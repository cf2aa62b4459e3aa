#include "proto/tls.h"

#include "absl/strings/str_cat.h"
#include "common/file.h"
#include "core/status_macros.h"

namespace drc::tls {

absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> ClientCredentials(
    const ClientFiles& files) {
  if (files.cert.empty() != files.key.empty()) {
    return absl::InvalidArgumentError(
        "a TLS client certificate needs its key, and a key its "
        "certificate (--tls-cert and --tls-key)");
  }
  if (files.ca.empty()) {
    if (!files.cert.empty()) {
      return absl::InvalidArgumentError(
          "a TLS client certificate needs the server's CA as well (--tls-ca)");
    }
    return grpc::InsecureChannelCredentials();
  }
  grpc::SslCredentialsOptions ssl;
  DRC_ASSIGN_OR_RETURN(std::string ca, common::ReadFileContents(files.ca, "the CA certificate"));
  ssl.pem_root_certs = std::move(ca);
  if (!files.cert.empty()) {
    DRC_ASSIGN_OR_RETURN(std::string cert, common::ReadFileContents(files.cert, "the certificate"));
    DRC_ASSIGN_OR_RETURN(std::string key, common::ReadFileContents(files.key, "the private key"));
    ssl.pem_cert_chain = std::move(cert);
    ssl.pem_private_key = std::move(key);
  }
  return grpc::SslCredentials(ssl);
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentials(
    const ServerFiles& files) {
  if (files.cert.empty() && files.key.empty()) {
    if (!files.client_ca.empty()) {
      return absl::InvalidArgumentError(
          "a client CA (mutual TLS) needs the server's own "
          "certificate and key (--tls-cert and --tls-key)");
    }
    return grpc::InsecureServerCredentials();
  }
  if (files.cert.empty() || files.key.empty()) {
    return absl::InvalidArgumentError("TLS needs both --tls-cert and --tls-key");
  }
  DRC_ASSIGN_OR_RETURN(std::string cert,
                       common::ReadFileContents(files.cert, "the TLS certificate"));
  DRC_ASSIGN_OR_RETURN(std::string key, common::ReadFileContents(files.key, "the TLS key"));
  grpc::SslServerCredentialsOptions ssl(GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  if (!files.client_ca.empty()) {
    DRC_ASSIGN_OR_RETURN(std::string ca,
                         common::ReadFileContents(files.client_ca, "the client CA"));
    ssl.pem_root_certs = std::move(ca);
    ssl.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  ssl.pem_key_cert_pairs.push_back({std::move(key), std::move(cert)});
  return grpc::SslServerCredentials(ssl);
}

}  // namespace drc::tls
