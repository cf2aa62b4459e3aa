#ifndef DRC_STORAGE_SHA256_H_
#define DRC_STORAGE_SHA256_H_

// SHA-256 digests (OpenSSL), as lower-case hex, for policy artifacts.
//
// Thread-safety: the functions are thread-safe; a Sha256 object is not.

#include <memory>
#include <string>
#include <string_view>

namespace drc::storage {

// The lower-case hex SHA-256 of `bytes`.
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

}  // namespace drc::storage

#endif  // DRC_STORAGE_SHA256_H_
