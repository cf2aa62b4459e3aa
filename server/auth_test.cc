#include "server/auth.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace drc::server {
namespace {

TEST(TokenTableTest, ParsesRolesNamesAndComments) {
  absl::StatusOr<TokenTable> t = TokenTable::Parse(
      "# fleet tokens\n"
      "operator op-secret-1 alice\n"
      "arm   arm-secret-1   # arm-1\n"
      "\n"
      "viewer view-secret-1\n"
      "trainer train-secret\n"
      "admin admin-secret\n");
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_EQ(t->size(), 5u);
}

TEST(TokenTableTest, RejectsMalformedFiles) {
  EXPECT_TRUE(absl::IsInvalidArgument(TokenTable::Parse("pilot abcdefgh\n").status()));
  EXPECT_TRUE(absl::IsInvalidArgument(TokenTable::Parse("operator\n").status()));
  EXPECT_TRUE(absl::IsInvalidArgument(TokenTable::Parse("operator short\n").status()));
  EXPECT_TRUE(
      absl::IsInvalidArgument(TokenTable::Parse("operator abcdefgh\narm abcdefgh\n").status()));
  absl::Status s = TokenTable::Parse("operator abcdefgh\nbogus x y z\n").status();
  EXPECT_NE(s.message().find("line 2"), std::string::npos) << s;
  EXPECT_TRUE(absl::IsNotFound(TokenTable::Load("/nonexistent/tokens").status()));
}

TEST(TokenTableTest, AnArmTokenWithANameIsBoundToThatArm) {
  absl::StatusOr<TokenTable> t = TokenTable::Parse(
      "arm arm-secret-1 arm-1\n"
      "arm arm-secret-shared\n");
  ASSERT_TRUE(t.ok()) << t.status();
  const Caller* bound = t->Find("arm-secret-1");
  ASSERT_NE(bound, nullptr);
  EXPECT_EQ(bound->bound_arm_id, "arm-1");
  EXPECT_TRUE(CheckArmIdentity(*bound, "arm-1").ok());
  absl::Status other = CheckArmIdentity(*bound, "arm-2");
  EXPECT_TRUE(absl::IsPermissionDenied(other)) << other;
  EXPECT_NE(other.message().find("'arm-1'"), std::string::npos) << other;
  EXPECT_NE(other.message().find("'arm-2'"), std::string::npos) << other;
  // Without a NAME the token may be any arm.
  const Caller* shared = t->Find("arm-secret-shared");
  ASSERT_NE(shared, nullptr);
  EXPECT_TRUE(shared->bound_arm_id.empty());
  EXPECT_TRUE(CheckArmIdentity(*shared, "arm-7").ok());
  EXPECT_EQ(t->Find("no-such-token"), nullptr);
}

TEST(ToGrpcTest, KeepsCodeAndMessage) {
  grpc::Status s = ToGrpc(absl::PermissionDeniedError("no"));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(s.error_message(), "no");
  EXPECT_TRUE(ToGrpc(absl::OkStatus()).ok());
}

// The TLS port's processor refuses from the metadata alone: no token, a malformed one, an
// unknown one; any known token passes (the role is the handler's to check).
TEST(TokenMetadataProcessorTest, RefusesAnUnknownOrMissingTokenFromTheMetadata) {
  absl::StatusOr<TokenTable> table = TokenTable::Parse("viewer view-secret-1\n");
  ASSERT_TRUE(table.ok()) << table.status();
  TokenMetadataProcessor processor(std::make_shared<const TokenTable>(*std::move(table)));
  EXPECT_FALSE(processor.IsBlocking());
  auto process = [&](const std::string& value) {
    const std::string key = "authorization";
    grpc::AuthMetadataProcessor::InputMetadata metadata;
    if (!value.empty()) metadata.emplace(grpc::string_ref(key), grpc::string_ref(value));
    grpc::AuthMetadataProcessor::OutputMetadata consumed, response;
    return processor.Process(metadata, nullptr, &consumed, &response);
  };
  EXPECT_TRUE(process("Bearer view-secret-1").ok());
  for (const std::string& bad :
       {std::string(), std::string("view-secret-1"), std::string("Bearer someone-elses-token")}) {
    const grpc::Status status = process(bad);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED) << bad;
    EXPECT_NE(status.error_message().find("before its request"), std::string::npos) << bad;
  }
}

// A connection's peer as gRPC's TLS layer describes it: only the properties the processor reads.
class FakePeer final : public grpc::AuthContext {
 public:
  void AddProperty(const std::string& key, const grpc::string_ref& value) override {
    properties_.emplace_back(key, std::string(value.data(), value.size()));
  }
  std::vector<grpc::string_ref> FindPropertyValues(const std::string& name) const override {
    std::vector<grpc::string_ref> values;
    for (const auto& [key, value] : properties_) {
      if (key == name) values.emplace_back(value);
    }
    return values;
  }
  bool IsPeerAuthenticated() const override { return !properties_.empty(); }
  std::vector<grpc::string_ref> GetPeerIdentity() const override {
    return FindPropertyValues("x509_common_name");
  }
  std::string GetPeerIdentityPropertyName() const override { return "x509_common_name"; }
  bool SetPeerIdentityPropertyName(const std::string&) override { return false; }
  grpc::AuthPropertyIterator begin() const override { return NoProperties(); }
  grpc::AuthPropertyIterator end() const override { return NoProperties(); }

 private:
  struct NoProperties : grpc::AuthPropertyIterator {};
  std::vector<std::pair<std::string, std::string>> properties_;
};

// --tls-bind-names: a named token passes only with a certificate of its name (common name or a
// subject alternative name); an unnamed token is not bound; without the option nothing is.
TEST(TokenMetadataProcessorTest, BindsANamedTokenToTheCertificateOfItsName) {
  absl::StatusOr<TokenTable> table = TokenTable::Parse(
      "arm arm-secret-1 arm-1\n"
      "operator op-secret-1 alice\n"
      "arm fleet-secret-1\n");
  ASSERT_TRUE(table.ok()) << table.status();
  auto tokens = std::make_shared<const TokenTable>(*std::move(table));
  TokenMetadataProcessor bound(tokens, /*bind_certificate_names=*/true);
  TokenMetadataProcessor unbound(tokens);
  auto process = [](TokenMetadataProcessor& processor, const std::string& token,
                    grpc::AuthContext* peer) {
    const std::string key = "authorization";
    const std::string value = "Bearer " + token;
    grpc::AuthMetadataProcessor::InputMetadata metadata;
    metadata.emplace(grpc::string_ref(key), grpc::string_ref(value));
    grpc::AuthMetadataProcessor::OutputMetadata consumed, response;
    return processor.Process(metadata, peer, &consumed, &response);
  };
  FakePeer arm_1, console, alice_by_san, nobody;
  arm_1.AddProperty("x509_common_name", "arm-1");
  console.AddProperty("x509_common_name", "drc-console");
  alice_by_san.AddProperty("x509_common_name", "desk-3");
  alice_by_san.AddProperty("x509_subject_alternative_name", "alice");

  EXPECT_TRUE(process(bound, "arm-secret-1", &arm_1).ok());
  EXPECT_TRUE(process(bound, "op-secret-1", &alice_by_san).ok());
  EXPECT_TRUE(process(bound, "fleet-secret-1", &console).ok());  // no NAME: not bound
  const grpc::Status stolen = process(bound, "arm-secret-1", &console);
  EXPECT_EQ(stolen.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(stolen.error_message(),
            "the token of 'arm-1' must come with a client certificate for 'arm-1'; this "
            "connection's certificate is for 'drc-console'");
  const grpc::Status without = process(bound, "op-secret-1", &nobody);
  EXPECT_EQ(without.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_NE(without.error_message().find("has no client certificate name"), std::string::npos);
  EXPECT_EQ(process(bound, "unknown-secret", &arm_1).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(process(unbound, "arm-secret-1", &console).ok());
}

}  // namespace
}  // namespace drc::server
