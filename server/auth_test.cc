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

TEST(ToGrpcTest, KeepsCodeAndMessage) {
  grpc::Status s = ToGrpc(absl::PermissionDeniedError("no"));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(s.error_message(), "no");
  EXPECT_TRUE(ToGrpc(absl::OkStatus()).ok());
}

}  // namespace
}  // namespace drc::server
