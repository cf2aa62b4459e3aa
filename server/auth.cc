#include "server/auth.h"

#include <fstream>
#include <sstream>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace drc::server {

const char* RoleName(Role role) {
  switch (role) {
    case Role::kOperator:
      return "operator";
    case Role::kArm:
      return "arm";
    case Role::kTrainer:
      return "trainer";
    case Role::kViewer:
      return "viewer";
    case Role::kAdmin:
      return "admin";
  }
  return "unknown";
}

absl::StatusOr<TokenTable> TokenTable::Parse(const std::string& text) {
  TokenTable table;
  int line_number = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_number;
    size_t hash = line.find('#');
    if (hash != absl::string_view::npos) line = line.substr(0, hash);
    std::vector<absl::string_view> fields =
        absl::StrSplit(line, absl::ByAnyChar(" \t\r"), absl::SkipEmpty());
    if (fields.empty()) continue;
    if (fields.size() < 2 || fields.size() > 3) {
      return absl::InvalidArgumentError(
          absl::StrCat("tokens line ", line_number, ": expected `ROLE TOKEN [NAME]`"));
    }
    Role role;
    if (fields[0] == "operator") {
      role = Role::kOperator;
    } else if (fields[0] == "arm") {
      role = Role::kArm;
    } else if (fields[0] == "trainer") {
      role = Role::kTrainer;
    } else if (fields[0] == "viewer") {
      role = Role::kViewer;
    } else if (fields[0] == "admin") {
      role = Role::kAdmin;
    } else {
      return absl::InvalidArgumentError(
          absl::StrCat("tokens line ", line_number, ": unknown role '", fields[0],
                       "' (roles: operator, arm, trainer, viewer, admin)"));
    }
    if (fields[1].size() < 8) {
      return absl::InvalidArgumentError(
          absl::StrCat("tokens line ", line_number, ": a token must have at least 8 characters"));
    }
    Caller caller;
    caller.role = role;
    caller.name = fields.size() == 3 ? std::string(fields[2])
                                     : absl::StrCat(RoleName(role), "#", line_number);
    caller.named = fields.size() == 3;
    if (role == Role::kArm && caller.named) caller.bound_arm_id = caller.name;
    if (!table.callers_.emplace(std::string(fields[1]), caller).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("tokens line ", line_number, ": this token is already listed"));
    }
  }
  return table;
}

absl::StatusOr<TokenTable> TokenTable::Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read tokens file ", path));
  std::stringstream text;
  text << in.rdbuf();
  absl::StatusOr<TokenTable> table = Parse(text.str());
  if (!table.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", table.status().message()));
  }
  if (table->size() == 0) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": no tokens (every call would fail)"));
  }
  return table;
}

absl::StatusOr<Caller> TokenTable::Authenticate(
    const std::multimap<grpc::string_ref, grpc::string_ref>& metadata) const {
  auto it = metadata.find("authorization");
  if (it == metadata.end()) {
    return absl::UnauthenticatedError("missing `authorization: Bearer TOKEN` metadata");
  }
  absl::string_view value(it->second.data(), it->second.size());
  if (!absl::ConsumePrefix(&value, "Bearer ")) {
    return absl::UnauthenticatedError("authorization metadata must be `Bearer TOKEN`");
  }
  const Caller* caller = Find(std::string(value));
  if (caller == nullptr) return absl::UnauthenticatedError("unknown token");
  return *caller;
}

absl::StatusOr<Caller> TokenTable::Check(const grpc::CallbackServerContext& context,
                                         std::initializer_list<Role> allowed) const {
  absl::StatusOr<Caller> caller = Authenticate(context.client_metadata());
  if (!caller.ok() || caller->role == Role::kAdmin) return caller;
  for (Role role : allowed) {
    if (caller->role == role) return caller;
  }
  std::string roles;
  for (Role role : allowed) absl::StrAppend(&roles, roles.empty() ? "" : ", ", RoleName(role));
  return absl::PermissionDeniedError(absl::StrCat(
      "a ", RoleName(caller->role), " token may not make this call (needs ", roles, " or admin)"));
}

const Caller* TokenTable::Find(const std::string& token) const {
  auto it = callers_.find(token);
  return it == callers_.end() ? nullptr : &it->second;
}

absl::Status CheckArmIdentity(const Caller& caller, const std::string& arm_id) {
  if (caller.bound_arm_id.empty() || caller.bound_arm_id == arm_id) return absl::OkStatus();
  return absl::PermissionDeniedError(absl::StrCat("this arm token belongs to arm '",
                                                  caller.bound_arm_id,
                                                  "'; it may not connect as arm '", arm_id, "'"));
}

absl::Status CheckCertificateName(const Caller& caller, const grpc::AuthContext* peer) {
  if (!caller.named) return absl::OkStatus();
  std::vector<std::string> names;
  if (peer != nullptr) {
    for (const char* property : {"x509_common_name", "x509_subject_alternative_name"}) {
      for (const grpc::string_ref& value : peer->FindPropertyValues(property)) {
        names.emplace_back(value.data(), value.size());
      }
    }
  }
  for (const std::string& name : names) {
    if (name == caller.name) return absl::OkStatus();
  }
  return absl::PermissionDeniedError(absl::StrCat(
      "the token of '", caller.name, "' must come with a client certificate for '", caller.name,
      "'; this connection's ",
      names.empty() ? "has no client certificate name"
                    : absl::StrCat("certificate is for '", absl::StrJoin(names, "', '"), "'")));
}

grpc::Status TokenMetadataProcessor::Process(const InputMetadata& metadata,
                                             grpc::AuthContext* context, OutputMetadata*,
                                             OutputMetadata*) {
  absl::StatusOr<Caller> caller = tokens_->Authenticate(metadata);
  if (!caller.ok()) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                        absl::StrCat(caller.status().message(),
                                     " (refused from the call's metadata, before its request)"));
  }
  if (bind_certificate_names_) {
    if (absl::Status bound = CheckCertificateName(*caller, context); !bound.ok()) {
      return ToGrpc(bound);
    }
  }
  return grpc::Status::OK;
}

grpc::Status ToGrpc(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()), std::string(status.message()));
}

}  // namespace drc::server
