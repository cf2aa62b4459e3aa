#include "server/auth.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace drc::server
