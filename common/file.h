#ifndef DRC_COMMON_FILE_H_
#define DRC_COMMON_FILE_H_

// Reading a whole file (tokens, certificates, specs, model files).

#include <string>

#include "absl/status/statusor.h"

namespace drc::common {

// The file's bytes. NOT_FOUND "cannot read <what> <path>" when it cannot be opened.
absl::StatusOr<std::string> ReadFileContents(const std::string& path, const std::string& what);

}  // namespace drc::common

#endif  // DRC_COMMON_FILE_H_
