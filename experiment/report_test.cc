#include "experiment/report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace drc::experiment {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// A results.json with one task, two rounds of success and one round of intervention.
json ResultsOf(uint64_t seed, double success0, double success1, double drc, double absolute) {
  json run;
  run["options"] = {{"seed", seed}, {"model", "mlp"}};
  run["paper"] = PaperFigures();
  run["duration_s"] = 100.0;
  json& t = run["tasks"]["harvest"];
  t["success"].push_back(
      {{"round", 0}, {"mean_score", success0}, {"policy_version", "v1"}, {"trials", 20}});
  t["success"].push_back(
      {{"round", 1}, {"mean_score", success1}, {"policy_version", "v2"}, {"trials", 20}});
  t["intervention"].push_back({{"round", 0},
                               {"method", "drc"},
                               {"episodes", 10},
                               {"from_steps_mean", drc},
                               {"mean_score", 0.5},
                               {"held_at_offset_cap_fraction", 0.25}});
  t["intervention"].push_back({{"round", 0},
                               {"method", "absolute"},
                               {"episodes", 10},
                               {"from_steps_mean", absolute},
                               {"mean_score", 1.0}});
  return run;
}

TEST(SummarizeRunsTest, MeanAndSampleStdOverRunsAndTheRatioPerRun) {
  const json summary =
      SummarizeRuns({ResultsOf(1, 0.2, 0.6, 0.1, 0.2), ResultsOf(2, 0.4, 0.8, 0.3, 0.3)});
  const json& t = summary["tasks"]["harvest"];
  EXPECT_NEAR(t["success/0"]["mean"].get<double>(), 0.3, 1e-12);
  EXPECT_NEAR(t["success/0"]["std"].get<double>(), std::sqrt(0.02), 1e-12);
  EXPECT_EQ(t["success/1"]["n"].get<int>(), 2);
  EXPECT_NEAR(t["rate/0/drc"]["mean"].get<double>(), 0.2, 1e-12);
  // The ratio is taken per run (0.5 and 1.0), not of the means (0.2 / 0.25).
  EXPECT_NEAR(t["ratio/0"]["mean"].get<double>(), 0.75, 1e-12);
  EXPECT_NEAR(t["corrected_score/0/absolute"]["mean"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(t["held_at_cap/0/drc"]["mean"].get<double>(), 0.25, 1e-12);
  EXPECT_EQ(summary["runs"].size(), 2u);
}

TEST(SummarizeRunsTest, OneRunHasZeroSpread) {
  const json summary = SummarizeRuns({ResultsOf(1, 0.2, 0.6, 0.1, 0.2)});
  EXPECT_EQ(summary["tasks"]["harvest"]["success/0"]["std"].get<double>(), 0.0);
}

TEST(WriteSummaryTest, WritesTheTablesAndRefusesAMissingRun) {
  const fs::path root = fs::temp_directory_path() / ("drc-summary-" + std::to_string(getpid()));
  fs::create_directories(root / "s1");
  fs::create_directories(root / "s2");
  std::ofstream(root / "s1" / "results.json") << ResultsOf(1, 0.2, 0.6, 0.1, 0.2).dump();
  std::ofstream(root / "s2" / "results.json") << ResultsOf(2, 0.4, 0.8, 0.3, 0.3).dump();
  ASSERT_TRUE(
      WriteSummary({(root / "s1").string(), (root / "s2").string()}, (root / "out").string()).ok());
  std::ifstream in(root / "out" / "summary.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("| 0 | 0.30 ± 0.14 | 0.15 |"), std::string::npos) << md;
  EXPECT_NE(md.find("0.75 ± 0.35"), std::string::npos) << md;
  EXPECT_TRUE(fs::exists(root / "out" / "summary.json"));

  const absl::Status missing = WriteSummary({(root / "nope").string()}, (root / "out").string());
  EXPECT_EQ(missing.code(), absl::StatusCode::kNotFound);
  json no_round = ResultsOf(3, 0.1, 0.1, 0.1, 0.1);
  no_round["tasks"]["harvest"]["success"][0].erase("round");
  std::ofstream(root / "s1" / "results.json") << no_round.dump();
  const absl::Status malformed = WriteSummary({(root / "s1").string()}, (root / "out").string());
  EXPECT_EQ(malformed.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(malformed.message().find("malformed"), std::string::npos) << malformed;
  std::ofstream(root / "s2" / "results.json") << "not json";
  EXPECT_EQ(WriteSummary({(root / "s2").string()}, (root / "out").string()).code(),
            absl::StatusCode::kInvalidArgument);
  fs::remove_all(root);
}

TEST(WriteReportTest, WritesTablesAndEveryPlot) {
  const fs::path dir = fs::temp_directory_path() / ("drc-report-" + std::to_string(getpid()));
  fs::create_directories(dir);
  json results = ResultsOf(1, 0.2, 0.6, 0.1, 0.2);
  results["options"]["arms"] = 3;
  results["tasks"]["harvest"]["transfer"]["round3"]["raspberry"] = {{"mean_score", 0.5}};
  ASSERT_TRUE(WriteReport(results, dir.string()).ok());
  std::ifstream in(dir / "report.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("0.50 (paper ~0.70)"), std::string::npos) << md;  // DRC 0.1 / absolute 0.2
  EXPECT_NE(md.find("![transfer](transfer.png)"), std::string::npos) << md;
  for (const char* png : {"intervention.png", "success.png", "transfer.png"}) {
    EXPECT_GT(fs::file_size(dir / png), 1000u) << png;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace drc::experiment
