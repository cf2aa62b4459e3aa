#include "proto/address.h"

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"

namespace drc::address {

absl::Status CheckHostPort(absl::string_view address, Use use) {
  if (absl::StartsWith(address, "unix:")) {
    if (address.size() > 5) return absl::OkStatus();
    return absl::InvalidArgumentError("'unix:' needs a socket path, e.g. unix:/run/drc.sock");
  }
  const auto bad = [&](absl::string_view why) {
    return absl::InvalidArgumentError(absl::StrCat(
        "address '", address, "' ", why, ": give HOST:PORT, e.g. 127.0.0.1:7700 or [::1]:7700",
        use == Use::kListen ? " (port 0 picks a free port)" : ""));
  };
  // The port follows the last ':' outside brackets; an IPv6 host must be bracketed.
  const size_t colon = address.rfind(':');
  const size_t bracket = address.rfind(']');
  if (colon == absl::string_view::npos || (bracket != absl::string_view::npos && colon < bracket)) {
    return bad("has no port");
  }
  const absl::string_view host = address.substr(0, colon);
  const absl::string_view port_text = address.substr(colon + 1);
  if (host.empty()) return bad("has no host");
  if (host.find(':') != absl::string_view::npos && !absl::StartsWith(host, "[")) {
    return bad("has an IPv6 host without brackets");
  }
  int port = -1;
  if (port_text.empty() || !absl::SimpleAtoi(port_text, &port) || port < 0 || port > 65535) {
    return bad("has no port number in 0-65535");
  }
  if (use == Use::kDial && port == 0) return bad("has port 0, which cannot be dialled");
  return absl::OkStatus();
}

}  // namespace drc::address
