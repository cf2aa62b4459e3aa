#ifndef DRC_PROTO_ADDRESS_H_
#define DRC_PROTO_ADDRESS_H_

// The HOST:PORT strings every drc binary listens on (--listen) or dials (--server, --trainer).
// gRPC fills in what is missing without a word (no port means 443 for a listener and 0 for a
// channel), so the binaries check the string themselves first and name the problem.

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace drc::address {

enum class Use {
  kListen,  // port 0 allowed: the system picks a free one
  kDial,    // a real port, 1-65535
};

// OK for "host:port", "[v6 address]:port" and gRPC's "unix:PATH"; INVALID_ARGUMENT naming the
// flag's value and what is wrong (no port, a port that is not a number in range, no host).
absl::Status CheckHostPort(absl::string_view address, Use use);

}  // namespace drc::address

#endif  // DRC_PROTO_ADDRESS_H_
