#ifndef DRC_COMMON_SHA256_H_
#define DRC_COMMON_SHA256_H_

// SHA-256 digests (OpenSSL), for policy artifacts: the artifact format's own digest, and the
// lower-case hex the server, the trainer and the arms compare.
//
// Thread-safety: the functions are thread-safe; a Sha256 object is not.

#include <array>
#include <memory>
#include <string>
#include <string_view>

namespace drc::common {

inline constexpr size_t kSha256Bytes = 32;

// The SHA-256 of `bytes`, and the same as lower-case hex.
std::array<unsigned char, kSha256Bytes> Sha256Digest(std::string_view bytes);
std::string Sha256Hex(std::string_view bytes);

// Incremental form, for artifacts that arrive in chunks.
class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void Update(std::string_view bytes);
  // The digest of everything given so far; the object must not be used afterwards.
  std::string FinishHex();

 private:
  struct Context;
  std::unique_ptr<Context> context_;
};

}  // namespace drc::common

#endif  // DRC_COMMON_SHA256_H_
