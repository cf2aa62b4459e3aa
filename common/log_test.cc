#include "common/log.h"

#include <thread>
#include <vector>

#include "gtest/gtest.h"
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
  EXPECT_NE(std::dynamic_pointer_cast<spdlog::sinks::stderr_color_sink_mt>(a->sinks()[0]), nullptr);
}

}  // namespace
}  // namespace drc::common
