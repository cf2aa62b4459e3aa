#include "server/heap_trim.h"

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>

namespace drc::server {

std::optional<int64_t> ResidentAnonymousBytes() {
  // statm: size resident shared text lib data dt, in pages; shared counts file-backed pages.
  std::ifstream statm("/proc/self/statm");
  int64_t size = 0, resident = 0, shared = 0;
  if (!(statm >> size >> resident >> shared)) return std::nullopt;
  return (resident - shared) * static_cast<int64_t>(sysconf(_SC_PAGESIZE));
}

HeapTrim TrimHeap() {
  const std::optional<int64_t> before = ResidentAnonymousBytes();
  const auto start = std::chrono::steady_clock::now();
  malloc_trim(0);
  HeapTrim trim;
  trim.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::optional<int64_t> after = ResidentAnonymousBytes();
  if (before && after) trim.released_bytes = std::max<int64_t>(0, *before - *after);
  return trim;
}

}  // namespace drc::server
