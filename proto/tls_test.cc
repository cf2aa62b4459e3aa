#include "proto/tls.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace drc::tls {
namespace {

TEST(TlsTest, NoFilesIsPlaintextAndHalfAPairIsRefused) {
  EXPECT_TRUE(ClientCredentials({}).ok());
  EXPECT_TRUE(ServerCredentials({}).ok());
  EXPECT_EQ(ClientCredentials({.ca = "ca.pem", .cert = "c.pem"}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ClientCredentials({.cert = "c.pem", .key = "c.key"}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ServerCredentials({.cert = "s.pem"}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ServerCredentials({.client_ca = "ca.pem"}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(TlsTest, AFileThatCannotBeReadIsNamedNotIgnored) {
  const std::string missing = "/nonexistent/drc-ca.pem";
  const absl::Status client = ClientCredentials({.ca = missing}).status();
  EXPECT_EQ(client.code(), absl::StatusCode::kNotFound);
  EXPECT_NE(client.message().find(missing), std::string::npos) << client;
  const std::filesystem::path pem = std::filesystem::temp_directory_path() / "drc_tls_test.pem";
  std::ofstream(pem) << "not really a certificate";
  const absl::Status key = ClientCredentials({.ca = pem, .cert = pem, .key = missing}).status();
  EXPECT_EQ(key.code(), absl::StatusCode::kNotFound);
  EXPECT_NE(key.message().find("private key"), std::string::npos) << key;
  std::filesystem::remove(pem);
}

}  // namespace
}  // namespace drc::tls
