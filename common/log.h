// The one logger of each drc component.
//
// Every component logs through ComponentLogger(name) ("server", "arm", "arm.link", "console",
// "policy"), never through a logger of its own making: the first call creates the logger and
// registers it with spdlog, so that spdlog::set_level (what --log-level of every drc binary
// calls) reaches it whether it was created before or after, and every later call, from any
// file or thread, returns that same logger.
//
// All component loggers write to one stderr sink: stdout belongs to a program's results (e.g.
// `drc-console --json`), and one sink keeps lines from different threads whole.

#ifndef DRC_COMMON_LOG_H_
#define DRC_COMMON_LOG_H_

#include <memory>
#include <string>

#include "spdlog/spdlog.h"

namespace drc::common {

// Thread-safe. The logger starts at spdlog's global level at the time it is created.
std::shared_ptr<spdlog::logger> ComponentLogger(const std::string& name);

// While one is alive, every component logger writes to `sink` instead of stderr (the live view
// keeps log lines in rows of its own instead of letting them run over its curses screen);
// stderr again once it is destroyed. Thread-safe against logging from any thread; one at a
// time (a second replaces the first until either ends).
class ScopedLogSink {
 public:
  explicit ScopedLogSink(spdlog::sink_ptr sink);
  ~ScopedLogSink();
  ScopedLogSink(const ScopedLogSink&) = delete;
  ScopedLogSink& operator=(const ScopedLogSink&) = delete;
};

}  // namespace drc::common

#endif  // DRC_COMMON_LOG_H_
