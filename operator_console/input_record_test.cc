#include "operator_console/input_record.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace drc::console {
namespace {

constexpr int64_t kSecond = 1'000'000'000;

RecordedSample Sample(double t_s, bool pedal, double dx, const std::string& arm = "a1") {
  RecordedSample sample;
  sample.t_s = t_s;
  sample.arm_id = arm;
  sample.handle.pedal = pedal;
  sample.handle.displacement.translation_m.x() = dx;
  return sample;
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          (name + "-" + std::to_string(::getpid()) + ".jsonl"))
      .string();
}

TEST(InputRecordTest, JsonLineRoundTrip) {
  RecordedSample sample = Sample(1.25, true, 0.012, "arm-7");
  sample.handle.displacement.rotation_rad = Eigen::Vector3d(0.1, -0.2, 0.3);
  sample.handle.has_gripper = true;
  sample.handle.gripper_opening = 0.25;
  absl::StatusOr<RecordedSample> back = SampleFromJsonLine(SampleToJsonLine(sample));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->t_s, 1.25);
  EXPECT_EQ(back->arm_id, "arm-7");
  EXPECT_TRUE(back->handle.pedal);
  EXPECT_EQ(back->handle.displacement.translation_m.x(), 0.012);
  EXPECT_EQ(back->handle.displacement.rotation_rad, sample.handle.displacement.rotation_rad);
  EXPECT_TRUE(back->handle.has_gripper);
  EXPECT_EQ(back->handle.gripper_opening, 0.25);
  EXPECT_FALSE(back->handle.indexing);
  sample.handle.indexing = true;
  absl::StatusOr<RecordedSample> regrip = SampleFromJsonLine(SampleToJsonLine(sample));
  ASSERT_TRUE(regrip.ok()) << regrip.status();
  EXPECT_TRUE(regrip->handle.indexing);
}

TEST(InputRecordTest, MalformedLinesAreRefused) {
  EXPECT_FALSE(SampleFromJsonLine("not json").ok());
  EXPECT_FALSE(SampleFromJsonLine(R"({"t_s": 1, "pedal": true})").ok());
  EXPECT_FALSE(SampleFromJsonLine(R"({"t_s": 1, "pedal": true, "d": [1, 2, 3]})").ok());
  EXPECT_FALSE(SampleFromJsonLine(R"({"t_s": "x", "pedal": true, "d": [0,0,0,0,0,0]})").ok());
  EXPECT_TRUE(SampleFromJsonLine(R"({"t_s": 0, "pedal": false, "d": [0,0,0,0,0,0]})").ok());
}

TEST(ReplaySourceTest, ReleasedUntilTheOriginIsSet) {
  auto replay = ReplaySource::FromSamples({Sample(0.0, true, 0.01)});
  EXPECT_FALSE(replay->Poll(5 * kSecond)->pedal);
  replay->SetOrigin(5 * kSecond);
  EXPECT_TRUE(replay->Poll(5 * kSecond)->pedal);
}

TEST(ReplaySourceTest, PlaysEachSampleAtItsTime) {
  auto replay = ReplaySource::FromSamples({Sample(0.0, false, 0.0), Sample(1.0, true, 0.0),
                                           Sample(1.5, true, 0.004), Sample(2.0, true, 0.008),
                                           Sample(2.5, false, 0.0)});
  const int64_t origin = 100 * kSecond;
  replay->SetOrigin(origin);
  EXPECT_FALSE(replay->Poll(origin + kSecond / 2)->pedal);
  EXPECT_TRUE(replay->Poll(origin + kSecond)->pedal);
  EXPECT_EQ(replay->Poll(origin + kSecond * 14 / 10)->displacement.translation_m.x(), 0.0);
  EXPECT_EQ(replay->Poll(origin + kSecond * 16 / 10)->displacement.translation_m.x(), 0.004);
  EXPECT_EQ(replay->Poll(origin + kSecond * 21 / 10)->displacement.translation_m.x(), 0.008);
  EXPECT_FALSE(replay->Poll(origin + kSecond * 25 / 10)->pedal);
  EXPECT_FALSE(replay->Poll(origin + 3 * kSecond)->pedal);
  EXPECT_EQ(replay->Poll(origin + 4 * kSecond).status().code(), absl::StatusCode::kOutOfRange);
  EXPECT_EQ(replay->TargetArm(), "a1");
}

TEST(ReplaySourceTest, ForceReleaseHoldsUntilTheRecordingLetsGo) {
  auto replay = ReplaySource::FromSamples({Sample(0.0, true, 0.001), Sample(1.0, true, 0.002),
                                           Sample(2.0, false, 0.0), Sample(3.0, true, 0.003)});
  replay->SetOrigin(0);
  EXPECT_TRUE(replay->Poll(kSecond / 2)->pedal);
  replay->ForceRelease();
  EXPECT_FALSE(replay->Poll(kSecond * 15 / 10)->pedal);
  EXPECT_FALSE(replay->Poll(kSecond * 25 / 10)->pedal);
  EXPECT_TRUE(replay->Poll(kSecond * 3)->pedal);
}

// A console that polls late (a stalled host) still lets go where the operator let go.
TEST(ReplaySourceTest, APollThatComesLateDoesNotSkipARelease) {
  auto replay = ReplaySource::FromSamples({Sample(0.0, true, 0.01), Sample(1.0, false, 0.0),
                                           Sample(1.02, true, 0.0), Sample(1.5, true, 0.002)});
  replay->SetOrigin(0);
  EXPECT_TRUE(replay->Poll(kSecond / 2)->pedal);
  // The poll due at 1.0 s comes at 1.1 s, past the release and the next press.
  EXPECT_FALSE(replay->Poll(kSecond * 11 / 10)->pedal);
  const absl::StatusOr<HandleState> pressed = replay->Poll(kSecond * 12 / 10);
  EXPECT_TRUE(pressed->pedal);
  EXPECT_EQ(pressed->displacement.translation_m.x(), 0.0);
  EXPECT_EQ(replay->Poll(kSecond * 16 / 10)->displacement.translation_m.x(), 0.002);
  // Held samples a late poll steps over are just the latest one.
  auto held = ReplaySource::FromSamples(
      {Sample(0.0, true, 0.001), Sample(1.0, true, 0.002), Sample(2.0, true, 0.003)});
  held->SetOrigin(0);
  EXPECT_TRUE(held->Poll(kSecond / 2)->pedal);
  EXPECT_EQ(held->Poll(kSecond * 25 / 10)->displacement.translation_m.x(), 0.003);
}

// Nor a re-grip with the indexing button: its displacement restarts at zero, which the arm must
// not read as the old clutch's.
TEST(ReplaySourceTest, APollThatComesLateDoesNotSkipAReGrip) {
  RecordedSample regrip = Sample(1.0, true, 0.0);
  regrip.handle.indexing = true;
  auto replay = ReplaySource::FromSamples(
      {Sample(0.0, true, 0.04), regrip, Sample(1.2, true, 0.001), Sample(1.5, true, 0.002)});
  replay->SetOrigin(0);
  EXPECT_EQ(replay->Poll(kSecond / 2)->displacement.translation_m.x(), 0.04);
  // The poll due at 1.0 s comes at 1.3 s, past the re-grip.
  const absl::StatusOr<HandleState> late = replay->Poll(kSecond * 13 / 10);
  EXPECT_TRUE(late->pedal);
  EXPECT_TRUE(late->indexing);
  const absl::StatusOr<HandleState> next = replay->Poll(kSecond * 14 / 10);
  EXPECT_FALSE(next->indexing);
  EXPECT_EQ(next->displacement.translation_m.x(), 0.001);
}

TEST(InputRecordTest, RecordThenReplayGivesTheSameStream) {
  const std::string path = TempPath("drc-console-record");
  std::vector<RecordedSample> sent;
  for (int i = 0; i < 100; ++i) {
    const bool pedal = i >= 20 && i < 70;
    sent.push_back(Sample(i * 0.02, pedal, pedal ? (i - 20) * 0.0005 : 0.0, "a2"));
  }
  {
    auto recorder = InputRecorder::Create(path, "test");
    ASSERT_TRUE(recorder.ok());
    for (const RecordedSample& sample : sent) ASSERT_TRUE((*recorder)->Record(sample).ok());
    // Released samples in a row are written once.
    EXPECT_EQ((*recorder)->samples_written(), 1 + 50 + 1);
  }
  absl::StatusOr<std::unique_ptr<ReplaySource>> replay = ReplaySource::Load(path);
  ASSERT_TRUE(replay.ok()) << replay.status();
  const int64_t origin = 7 * kSecond;
  (*replay)->SetOrigin(origin);
  for (const RecordedSample& sample : sent) {
    const int64_t at = origin + static_cast<int64_t>(sample.t_s * 1e9) + 1000;
    absl::StatusOr<HandleState> played = (*replay)->Poll(at);
    ASSERT_TRUE(played.ok());
    EXPECT_EQ(played->pedal, sample.handle.pedal) << sample.t_s;
    EXPECT_EQ(played->displacement.translation_m.x(), sample.handle.displacement.translation_m.x());
  }
  EXPECT_EQ((*replay)->TargetArm(), "a2");
  std::remove(path.c_str());
}

TEST(InputRecordTest, LoadRefusesTimeGoingBackwards) {
  const std::string path = TempPath("drc-console-backwards");
  {
    std::ofstream out(path);
    out << R"({"drc_input":1,"source":"x"})"
        << "\n";
    out << R"({"t_s": 2, "pedal": false, "d": [0,0,0,0,0,0]})"
        << "\n";
    out << R"({"t_s": 1, "pedal": false, "d": [0,0,0,0,0,0]})"
        << "\n";
  }
  absl::StatusOr<std::unique_ptr<ReplaySource>> replay = ReplaySource::Load(path);
  EXPECT_EQ(replay.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(replay.status().message().find("line 3"), std::string::npos);
  std::remove(path.c_str());
  EXPECT_EQ(ReplaySource::Load(path).status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace drc::console
