#ifndef DRC_SERVER_AUTH_H_
#define DRC_SERVER_AUTH_H_

// Bearer-token authentication with one role per token.
//
// The tokens file holds one `ROLE TOKEN [NAME]` entry per line (roles: operator, arm, trainer,
// viewer, admin); `#` starts a comment. NAME, when given, is who the token belongs to and is
// written to the audit log. An arm token's NAME is the one arm id it may connect as (the server
// refuses a hello for any other id); an arm token without a NAME may connect as any arm, which
// suits a lab where every arm shares one token. Calls carry "authorization: Bearer TOKEN"
// metadata.
//
// Thread-safety: a TokenTable is immutable after construction and safe to share.

#include <initializer_list>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>

#include "absl/status/statusor.h"
#include "grpcpp/grpcpp.h"
#include "grpcpp/security/auth_metadata_processor.h"

namespace drc::server {

enum class Role { kOperator, kArm, kTrainer, kViewer, kAdmin };

const char* RoleName(Role role);

struct Caller {
  Role role = Role::kViewer;
  // The token's NAME, or "<role>#<line>" when the file gives none.
  std::string name;
  // For an arm token with a NAME: the only arm id it may connect as. Empty: any.
  std::string bound_arm_id;
  // Whether the tokens file gave the NAME.
  bool named = false;
};

// OK when `caller` may connect as arm `arm_id`; PERMISSION_DENIED naming both ids otherwise.
absl::Status CheckArmIdentity(const Caller& caller, const std::string& arm_id);

class TokenTable {
 public:
  // INVALID_ARGUMENT naming the line for a malformed entry, an unknown role or a repeated token.
  static absl::StatusOr<TokenTable> Parse(const std::string& text);
  static absl::StatusOr<TokenTable> Load(const std::string& path);

  // The caller a call's "authorization: Bearer TOKEN" metadata names; UNAUTHENTICATED when it
  // has no bearer token or an unknown one.
  absl::StatusOr<Caller> Authenticate(
      const std::multimap<grpc::string_ref, grpc::string_ref>& metadata) const;

  // Authenticate, then PERMISSION_DENIED when the caller's role is not among `allowed` (admin
  // is always allowed).
  absl::StatusOr<Caller> Check(const grpc::CallbackServerContext& context,
                               std::initializer_list<Role> allowed) const;

  // The caller a token names, or nullptr for an unknown token.
  const Caller* Find(const std::string& token) const;

  size_t size() const { return callers_.size(); }

 private:
  std::unordered_map<std::string, Caller> callers_;
};

// On a TLS server: refuses a call whose metadata names no known token as soon as its metadata
// arrives, before gRPC reads its request, so that a client without a token cannot make the
// server receive and parse a body of up to the receive limit. The handlers still check the
// token's role. gRPC offers this hook only for secure credentials: a plaintext server refuses
// such a call in the handler, after a unary call's request was received (docs/deployment.md).
//
// With `bind_certificate_names` (mutual TLS, drc-server --tls-bind-names), a token with a NAME
// is accepted only over a connection whose client certificate names the same: its subject
// common name or one of its subject alternative names equals NAME (PERMISSION_DENIED naming
// both otherwise). A stolen token is then no use without its holder's key, and an arm's token
// and certificate name one arm. Tokens without a NAME are not bound.
class TokenMetadataProcessor final : public grpc::AuthMetadataProcessor {
 public:
  explicit TokenMetadataProcessor(std::shared_ptr<const TokenTable> tokens,
                                  bool bind_certificate_names = false)
      : tokens_(std::move(tokens)), bind_certificate_names_(bind_certificate_names) {}

  // A table lookup: runs on the call's own thread.
  bool IsBlocking() const override { return false; }
  grpc::Status Process(const InputMetadata& metadata, grpc::AuthContext* context,
                       OutputMetadata* consumed, OutputMetadata* response) override;

 private:
  std::shared_ptr<const TokenTable> tokens_;
  const bool bind_certificate_names_;
};

// OK when the client certificate of `peer` (gRPC's x509_common_name and
// x509_subject_alternative_name properties) names `caller.name`, or the caller is not named;
// PERMISSION_DENIED naming what the certificate does name otherwise (or that there is none).
absl::Status CheckCertificateName(const Caller& caller, const grpc::AuthContext* peer);

// The gRPC status for an absl status (the codes map one to one).
grpc::Status ToGrpc(const absl::Status& status);

}  // namespace drc::server

#endif  // DRC_SERVER_AUTH_H_
