#ifndef DRC_TESTS_END_TO_END_TEST_DIR_H_
#define DRC_TESTS_END_TO_END_TEST_DIR_H_

// What the cross-process tests share besides common/child_process: the names they use from it
// and a folder of their own for databases, spools, tokens and logs.

#include <unistd.h>

#include <filesystem>
#include <string>

#include "common/child_process.h"

namespace drc::e2e {

using common::ChildProcess;
using common::PickFreePort;
using common::WaitForPort;
namespace fs = std::filesystem;

// An empty folder under the system's temporary directory named `prefix` and this process's id
// (tests of one binary that run at the same time do not share it). Whatever was left there by
// an earlier run is removed first; the test removes it when done.
inline fs::path FreshTestDir(const std::string& prefix) {
  const fs::path dir = fs::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace drc::e2e

#endif  // DRC_TESTS_END_TO_END_TEST_DIR_H_
