#include "common/log.h"

#include <mutex>

#include "spdlog/sinks/stdout_color_sinks.h"

namespace drc::common {

std::shared_ptr<spdlog::logger> ComponentLogger(const std::string& name) {
  // spdlog's registry is thread-safe, but "get, else create and register" is two steps: the
  // mutex makes it one, so two first calls cannot both register.
  static std::mutex mutex;
  static const auto stderr_sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  std::lock_guard<std::mutex> lock(mutex);
  if (std::shared_ptr<spdlog::logger> existing = spdlog::get(name)) return existing;
  auto created = std::make_shared<spdlog::logger>(name, stderr_sink);
  created->set_level(spdlog::get_level());
  spdlog::register_logger(created);
  return created;
}

}  // namespace drc::common
