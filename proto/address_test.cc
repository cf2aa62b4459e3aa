#include "proto/address.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace drc::address {
namespace {

using ::testing::HasSubstr;

TEST(AddressTest, AcceptsHostPortIpv6AndUnix) {
  EXPECT_TRUE(CheckHostPort("127.0.0.1:7700", Use::kDial).ok());
  EXPECT_TRUE(CheckHostPort("localhost:0", Use::kListen).ok());
  EXPECT_TRUE(CheckHostPort("[::1]:7700", Use::kDial).ok());
  EXPECT_TRUE(CheckHostPort("0.0.0.0:65535", Use::kListen).ok());
  EXPECT_TRUE(CheckHostPort("unix:/run/drc.sock", Use::kListen).ok());
}

TEST(AddressTest, NamesWhatIsMissing) {
  EXPECT_THAT(CheckHostPort("127.0.0.1", Use::kListen).message(), HasSubstr("has no port"));
  EXPECT_THAT(CheckHostPort("[::1]", Use::kDial).message(), HasSubstr("has no port"));
  EXPECT_THAT(CheckHostPort(":7700", Use::kDial).message(), HasSubstr("has no host"));
  EXPECT_THAT(CheckHostPort("host:http", Use::kDial).message(), HasSubstr("0-65535"));
  EXPECT_THAT(CheckHostPort("host:70000", Use::kListen).message(), HasSubstr("0-65535"));
  EXPECT_THAT(CheckHostPort("host:", Use::kListen).message(), HasSubstr("0-65535"));
  EXPECT_THAT(CheckHostPort("::1:7700", Use::kDial).message(), HasSubstr("without brackets"));
  EXPECT_THAT(CheckHostPort("unix:", Use::kListen).message(), HasSubstr("socket path"));
  // Port 0 means "any free port" for a listener only.
  EXPECT_THAT(CheckHostPort("127.0.0.1:0", Use::kDial).message(), HasSubstr("port 0"));
  EXPECT_THAT(CheckHostPort("127.0.0.1", Use::kListen).message(), HasSubstr("e.g. 127.0.0.1:7700"));
}

}  // namespace
}  // namespace drc::address
