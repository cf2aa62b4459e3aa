#ifndef DRC_SERVER_HEAP_TRIM_H_
#define DRC_SERVER_HEAP_TRIM_H_

// Hands the pages of freed heap memory back to the system, so drc-server's resident size stays
// flat after bursts of traffic (drc-server calls it every --heap-trim-period-s).
//
// Why: glibc's arenas keep the pages of freed blocks that lie between blocks still in use.
// fleet_bench (8 arms, hour-equivalents of a fleet's traffic) measured drc-server's live heap
// flat at about 4 MiB while the freed bytes kept grew from 5 to 14-16 MiB and the resident size
// by 16-34 % against the warm-up; trimming every second kept it at -4 to -1 %. Growth-
// triggered trimming (2 MiB of resident growth) was measured too and did worse on both counts
// (+6 to +14 %, each trim longer: it releases more at a time). jemalloc under LD_PRELOAD moved
// the resident size by -8 to +8 % from a higher start.
//
// Cost: malloc_trim(0) holds each arena's lock while it walks it and releases its free pages
// (about 3 us per 4 KiB page released, plus ~0.3 ms to walk a heap with nothing to release,
// measured here), so a thread allocating in that arena meanwhile waits; released pages fault in
// again when reused. Trimming often keeps each trim short.
//
// Thread-safety: the functions may be called from any thread.

#include <cstdint>
#include <optional>

namespace drc::server {

struct HeapTrim {
  double seconds = 0.0;        // wall time of the trim (the longest any arena's lock was held)
  int64_t released_bytes = 0;  // resident anonymous bytes before minus after (0 if it rose)
};

// Releases every arena's free pages (malloc_trim(0)) and measures it.
HeapTrim TrimHeap();

// Resident anonymous bytes of this process now (resident minus file-backed pages, from
// /proc/self/statm); nullopt when it cannot be read.
std::optional<int64_t> ResidentAnonymousBytes();

}  // namespace drc::server

#endif  // DRC_SERVER_HEAP_TRIM_H_
