#include "common/log.h"

#include <mutex>

#include "spdlog/sinks/base_sink.h"
#include "spdlog/sinks/stdout_color_sinks.h"

namespace drc::common {
namespace {

// The one sink of every component logger: stderr, or where a ScopedLogSink routes it. The
// switch happens under the sink's own mutex, the one every log call takes.
class RoutingSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  RoutingSink()
      : stderr_(std::make_shared<spdlog::sinks::stderr_color_sink_mt>()), target_(stderr_) {}
  void Route(spdlog::sink_ptr to) {
    std::lock_guard<std::mutex> lock(mutex_);
    target_ = to != nullptr ? std::move(to) : stderr_;
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& message) override { target_->log(message); }
  void flush_() override { target_->flush(); }

 private:
  const spdlog::sink_ptr stderr_;
  spdlog::sink_ptr target_;
};

const std::shared_ptr<RoutingSink>& TheSink() {
  static const auto sink = std::make_shared<RoutingSink>();
  return sink;
}

}  // namespace

ScopedLogSink::ScopedLogSink(spdlog::sink_ptr sink) { TheSink()->Route(std::move(sink)); }
ScopedLogSink::~ScopedLogSink() { TheSink()->Route(nullptr); }

std::shared_ptr<spdlog::logger> ComponentLogger(const std::string& name) {
  // spdlog's registry is thread-safe, but "get, else create and register" is two steps: the
  // mutex makes it one, so two first calls cannot both register.
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  if (std::shared_ptr<spdlog::logger> existing = spdlog::get(name)) return existing;
  auto created = std::make_shared<spdlog::logger>(name, TheSink());
  created->set_level(spdlog::get_level());
  spdlog::register_logger(created);
  return created;
}

}  // namespace drc::common
