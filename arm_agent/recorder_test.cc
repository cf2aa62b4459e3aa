#include "arm_agent/recorder.h"

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "absl/synchronization/mutex.h"

namespace drc::arm {
namespace {

// The recorder against an in-memory spool and a link that is never started (lockstep options:
// the recorder sends no telemetry, so nothing waits on a server).
class RecorderTest : public ::testing::Test {
 protected:
  RecorderTest()
      : spool_(*Spool::Open(":memory:")),
        clock_(ClockMode::kLockstep, 0.1, 1.0, [this] { return steady_ns_.load(); }),
        link_(UnreachableServer(), drc::v1::ArmHello(), spool_.get(), &spool_mutex_,
              LinkCallbacks()),
        telemetry_(&clock_, 0.05, &link_, &counters_) {}

  static LinkConfig UnreachableServer() {
    LinkConfig config;
    config.server_address = "127.0.0.1:1";
    return config;
  }

  Recorder MakeRecorder() {
    RecorderOptions options;
    options.send_telemetry = false;
    return Recorder(options, &clock_, spool_.get(), &spool_mutex_, &link_, nullptr, &telemetry_,
                    &counters_);
  }

  static LoopOutput Event(LoopOutput::Kind kind, const std::string& episode_id) {
    LoopOutput output;
    output.kind = kind;
    output.event.set_episode_id(episode_id);
    if (kind == LoopOutput::Kind::kEpisodeStart) output.event.mutable_start()->set_seed(3);
    if (kind == LoopOutput::Kind::kEpisodeEnd) output.event.mutable_end()->set_outcome("timeout");
    return output;
  }

  static LoopOutput Step(int64_t index) {
    LoopOutput output;
    output.kind = LoopOutput::Kind::kStep;
    output.step.step = index;
    return output;
  }

  std::vector<SpooledItem> Spooled() {
    absl::MutexLock lock(&spool_mutex_);
    return *spool_->ReadAfter(0, 100);
  }

  std::atomic<int64_t> steady_ns_{0};
  absl::Mutex spool_mutex_;
  std::unique_ptr<Spool> spool_;
  ArmClock clock_;
  TelemetryCounters counters_;
  ServerLink link_;
  TelemetrySender telemetry_;
};

TEST_F(RecorderTest, SpoolsStepsAndEventsInTheLoopsOrder) {
  Recorder recorder = MakeRecorder();
  recorder.Start();
  recorder.Emit(Event(LoopOutput::Kind::kEpisodeStart, "arm-1"));
  for (int64_t i = 1; i <= 3; ++i) recorder.Emit(Step(i));
  recorder.Emit(Event(LoopOutput::Kind::kEpisodeEnd, "arm-1"));
  recorder.Emit(LoopOutput());  // idle: telemetry only, nothing spooled
  recorder.Finish();

  const std::vector<SpooledItem> items = Spooled();
  ASSERT_EQ(items.size(), 5u);
  EXPECT_TRUE(items[0].event.has_start());
  for (int i = 1; i <= 3; ++i) {
    ASSERT_TRUE(items[i].is_step) << i;
    EXPECT_EQ(items[i].step.episode_id(), "arm-1");
    EXPECT_EQ(items[i].step.step_index(), static_cast<uint32_t>(i));
  }
  EXPECT_TRUE(items[4].event.has_end());
  EXPECT_EQ(recorder.overruns(), 0u);
  absl::MutexLock lock(&spool_mutex_);
  EXPECT_EQ(*spool_->OpenEpisode(), "");  // the end closed it
  EXPECT_EQ(*spool_->PendingSteps(), 3);
}

TEST_F(RecorderTest, AnEpisodeLeftOpenByAnEarlierRunIsClosedAsAborted) {
  {
    Recorder crashed = MakeRecorder();
    crashed.Start();
    crashed.Emit(Event(LoopOutput::Kind::kEpisodeStart, "arm-1"));
    crashed.Emit(Step(1));
    crashed.Finish();
  }
  Recorder restarted = MakeRecorder();
  restarted.CloseOrphanedEpisode();

  const std::vector<SpooledItem> items = Spooled();
  ASSERT_EQ(items.size(), 3u);
  ASSERT_TRUE(items[2].event.has_end());
  EXPECT_EQ(items[2].event.episode_id(), "arm-1");
  EXPECT_EQ(items[2].event.end().outcome(), "aborted");
  absl::MutexLock lock(&spool_mutex_);
  EXPECT_EQ(*spool_->OpenEpisode(), "");
}

}  // namespace
}  // namespace drc::arm
