#include "common/log.h"

#include <thread>
#include <vector>

#include "gtest/gtest.h"
#include "spdlog/sinks/ringbuffer_sink.h"
#include "spdlog/sinks/stdout_color_sinks.h"

namespace drc::common {
namespace {

TEST(ComponentLoggerTest, EveryCallerGetsTheSameRegisteredLogger) {
  std::vector<std::shared_ptr<spdlog::logger>> seen(8);
  std::vector<std::thread> threads;
  for (auto& slot : seen) threads.emplace_back([&slot] { slot = ComponentLogger("test.same"); });
  for (auto& thread : threads) thread.join();
  for (const auto& logger : seen) EXPECT_EQ(logger, seen.front());
  EXPECT_EQ(spdlog::get("test.same"), seen.front());
}

TEST(ComponentLoggerTest, TheLogLevelReachesLoggersCreatedBeforeAndAfterIt) {
  const spdlog::level::level_enum before = spdlog::get_level();
  std::shared_ptr<spdlog::logger> early = ComponentLogger("test.early");
  spdlog::set_level(spdlog::level::debug);
  std::shared_ptr<spdlog::logger> late = ComponentLogger("test.late");
  EXPECT_EQ(early->level(), spdlog::level::debug);
  EXPECT_EQ(late->level(), spdlog::level::debug);
  spdlog::set_level(before);
  EXPECT_EQ(early->level(), before);
}

TEST(ComponentLoggerTest, ComponentsShareOneStderrSink) {
  std::shared_ptr<spdlog::logger> a = ComponentLogger("test.a");
  std::shared_ptr<spdlog::logger> b = ComponentLogger("test.b");
  ASSERT_EQ(a->sinks().size(), 1u);
  ASSERT_EQ(b->sinks().size(), 1u);
  EXPECT_EQ(a->sinks()[0], b->sinks()[0]);
}

TEST(ComponentLoggerTest, AScopedSinkTakesEveryComponentsLinesWhileItLives) {
  std::shared_ptr<spdlog::logger> early = ComponentLogger("test.scoped.early");
  auto ring = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(10);
  {
    ScopedLogSink scoped(ring);
    early->warn("first {}", 1);
    ComponentLogger("test.scoped.late")->warn("second");
  }
  early->warn("after the scope: to stderr");
  const std::vector<std::string> lines = ring->last_formatted();
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NE(lines[0].find("first 1"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("test.scoped.early"), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find("second"), std::string::npos) << lines[1];
}

}  // namespace
}  // namespace drc::common
