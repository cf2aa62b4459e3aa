#include "experiment/report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "common/stats.h"

namespace drc::experiment {

using stats::Interval;
using stats::WilsonInterval;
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

// A success entry as protocol.cc writes it today, from each scene's score.
json SuccessOf(int round, const std::string& version, const std::map<int, double>& scores) {
  json entry = {{"round", round}, {"policy_version", version}, {"label", "eval"}};
  int successes = 0;
  double sum = 0.0;
  for (const auto& [seed, score] : scores) {
    entry["scores_by_scene"][std::to_string(seed)] = score;
    successes += score >= 1.0;
    sum += score;
  }
  const int trials = static_cast<int>(scores.size());
  entry["trials"] = trials;
  entry["successes"] = successes;
  entry["mean_score"] = sum / trials;
  entry["full_success_fraction"] = static_cast<double>(successes) / trials;
  entry["interval95"] = {0.0, 1.0};  // Not read: the report recomputes it from the counts.
  return entry;
}

// Scores 1 on the seeds in [first, last], 0 elsewhere on seeds 100..119.
std::map<int, double> FullOn(int first, int last) {
  std::map<int, double> scores;
  for (int seed = 100; seed < 120; ++seed) scores[seed] = first <= seed && seed <= last ? 1.0 : 0.0;
  return scores;
}

// A new-style results.json: round 0 and round 1 on seeds 100..119, one ablation mode on the same
// scenes and one intervention row with its uncorrected twin. Run 1 has round 0 full on 100..104
// (half on the odd seeds above), round 1 full on 100 and 105..116, the ablation full on 100..102
// and 105..110; run 2 has round 0 full on 100..109, round 1 on 100..117, the ablation on
// 100..104.
json NewResultsOf(int run) {
  json results = ResultsOf(static_cast<uint64_t>(run), 0.0, 0.0, 0.1, 0.2);
  results["options"]["arms"] = 3;
  results["options"]["corrections"] = "interventions";
  json& t = results["tasks"]["harvest"];
  std::map<int, double> round0 = run == 1 ? FullOn(100, 104) : FullOn(100, 109);
  if (run == 1) {
    for (int seed = 105; seed < 120; seed += 2) round0[seed] = 0.5;
  }
  std::map<int, double> round1 = run == 1 ? FullOn(105, 116) : FullOn(100, 117);
  round1[100] = 1.0;
  std::map<int, double> ablation = run == 1 ? FullOn(105, 110) : FullOn(100, 104);
  for (int seed = 100; run == 1 && seed <= 102; ++seed) ablation[seed] = 1.0;
  t["success"] = {SuccessOf(0, "v1", round0), SuccessOf(1, "v2", round1)};
  t["ablation"].push_back({{"mode", "interventions"},
                           {"description", "held and decaying steps"},
                           {"policy_version", "v9"},
                           {"corrected_episodes", 10},
                           {"success", SuccessOf(1, "v9", ablation)}});
  json& drc = t["intervention"][0];
  drc["scores_by_scene"] = {{"200", 1.0}, {"201", 1.0}, {"202", 0.5}, {"203", 0.0}, {"204", 1.0}};
  drc["uncorrected"] =
      SuccessOf(0, "v1", {{200, 0.0}, {201, 1.0}, {202, 0.0}, {203, 0.5}, {204, 0.0}, {205, 1.0}});
  return results;
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// How often `needle` occurs in `text`.
int Count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// The whitespace-separated fields of the first line of `text` that starts with `prefix`.
std::vector<std::string> FieldsOf(const std::string& text, const std::string& prefix) {
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(prefix, 0) != 0) continue;
    std::istringstream words(line);
    std::vector<std::string> fields;
    for (std::string word; words >> word;) fields.push_back(word);
    return fields;
  }
  return {};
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

TEST(SummarizeRunsTest, PoolsCountsAndPairsScenesOverRuns) {
  const json summary = SummarizeRuns({NewResultsOf(1), NewResultsOf(2)});
  const json& pooled = summary["tasks"]["harvest"]["pooled"];
  // Round 0: 5/20 + 10/20; round 1: 13/20 + 18/20.
  EXPECT_EQ(pooled["success"]["0"]["successes"].get<int>(), 15);
  EXPECT_EQ(pooled["success"]["0"]["trials"].get<int>(), 40);
  EXPECT_EQ(pooled["success"]["0"]["runs"].get<int>(), 2);
  EXPECT_NEAR(pooled["success"]["0"]["interval95"][0].get<double>(), 0.2422298, 1e-6);
  EXPECT_NEAR(pooled["success"]["0"]["interval95"][1].get<double>(), 0.5296757, 1e-6);
  EXPECT_NEAR(pooled["success"]["0"]["mean_score"].get<double>(), (9.0 + 10.0) / 40, 1e-12);
  EXPECT_EQ(pooled["success"]["1"]["successes"].get<int>(), 31);
  // Paired: run 1 has both 1, only round 0 4, only round 1 12, neither 3; run 2 has 10, 0, 8, 2.
  const json& versus = pooled["last_vs_round0"];
  EXPECT_EQ(versus["last_round"].get<int>(), 1);
  const json& paired = versus["paired"];
  EXPECT_EQ(paired["scenes"].get<int>(), 40);
  EXPECT_EQ(paired["both"].get<int>(), 11);
  EXPECT_EQ(paired["only_round0"].get<int>(), 4);
  EXPECT_EQ(paired["only_last"].get<int>(), 20);
  EXPECT_EQ(paired["neither"].get<int>(), 5);
  EXPECT_EQ(paired["runs"].get<int>(), 2);
  EXPECT_NEAR(paired["mcnemar_p"].get<double>(), 0.001543879508972168, 1e-12);
  EXPECT_NEAR(versus["fisher_p"].get<double>(), 0.0005915939770083987, 1e-12);
  // Ablation: 9/20 + 5/20; against round 0, only round 0 2 + 5, only ablation 6 + 0.
  const json& ablation = pooled["ablation"]["interventions"];
  EXPECT_EQ(ablation["successes"].get<int>(), 14);
  EXPECT_EQ(ablation["trials"].get<int>(), 40);
  EXPECT_EQ(ablation["corrected_episodes"].get<int>(), 20);
  EXPECT_NEAR(ablation["interval95"][0].get<double>(), 0.2213453, 1e-6);
  EXPECT_EQ(ablation["paired_vs_round0"]["only_round0"].get<int>(), 7);
  EXPECT_EQ(ablation["paired_vs_round0"]["only_ablation"].get<int>(), 6);
  EXPECT_NEAR(ablation["paired_vs_round0"]["mcnemar_p"].get<double>(), 1.0, 1e-12);
  // The spread over runs is still there beside the pooled counts.
  EXPECT_NEAR(summary["tasks"]["harvest"]["success/0"]["mean"].get<double>(), 0.475, 1e-12);
}

// An Intervention() row with per-scene intervention steps and scores.
json CorrectedRow(const std::string& method, const std::map<int, std::pair<int, double>>& scenes,
                  const json& failures) {
  json row = {{"round", 0},
              {"method", method},
              {"episodes", scenes.size()},
              {"from_steps_mean", 0.1},
              {"failures", failures}};
  for (const auto& [seed, steps_score] : scenes) {
    row["intervention_steps_by_scene"][std::to_string(seed)] = steps_score.first;
    row["scores_by_scene"][std::to_string(seed)] = steps_score.second;
  }
  return row;
}

TEST(SummarizeRunsTest, PoolsDrcAgainstAbsoluteOnPairedScenesAndTheFailureCauses) {
  std::vector<json> runs;
  for (int seed : {1, 2}) {
    json run = ResultsOf(seed, 0.5, 0.5, 0.1, 0.1);
    json& t = run["tasks"]["harvest"];
    t["success"][0]["failures"] = {{"early_close", seed}, {"timeout", 1}};
    // DRC needs 30 steps where absolute needs 60 on scene a, 10 against 10 on scene b; a
    // scene only one method ran does not count.
    t["intervention"] = json::array(
        {CorrectedRow("drc", {{seed * 10, {30, 1.0}}, {seed * 10 + 1, {10, 0.0}}, {99, {500, 1.0}}},
                      {{"stem_tear", 1}}),
         CorrectedRow("absolute", {{seed * 10, {60, 1.0}}, {seed * 10 + 1, {10, 1.0}}},
                      json::object())});
    // The sweep: one scale, absolute and DRC at one half-life on the same scenes.
    t["sweep"].push_back(
        {{"settle_scale", 1.0},
         {"rows", json::array({CorrectedRow("absolute", {{7, {40, 1.0}}}, json::object()), [&] {
                                 json drc = CorrectedRow("drc", {{7, {20, 1.0}}}, json::object());
                                 drc["half_life_s"] = 3.0;
                                 return drc;
                               }()})}});
    runs.push_back(run);
  }
  const json pooled = SummarizeRuns(runs)["tasks"]["harvest"]["pooled"];
  EXPECT_EQ(pooled["success"]["0"]["failures"]["early_close"].get<int>(), 3);
  EXPECT_EQ(pooled["success"]["0"]["failures"]["timeout"].get<int>(), 2);
  const json& r = pooled["methods"]["0"];
  EXPECT_EQ(r["scenes"].get<int>(), 4);
  EXPECT_EQ(r["runs"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(r["drc_intervention_steps"].get<double>(), 80.0);
  EXPECT_DOUBLE_EQ(r["absolute_intervention_steps"].get<double>(), 140.0);
  EXPECT_NEAR(r["ratio"].get<double>(), 80.0 / 140.0, 1e-12);
  // The bootstrap interval holds the ratio and stays within the per-scene extremes (0.5, 1).
  EXPECT_LE(r["ratio_interval95"][0].get<double>(), r["ratio"].get<double>());
  EXPECT_GE(r["ratio_interval95"][1].get<double>(), r["ratio"].get<double>());
  EXPECT_GE(r["ratio_interval95"][0].get<double>(), 0.5 - 1e-12);
  EXPECT_LE(r["ratio_interval95"][1].get<double>(), 1.0 + 1e-12);
  EXPECT_EQ(r["scenes_drc_fewer"].get<int>(), 2);
  EXPECT_EQ(r["scenes_absolute_fewer"].get<int>(), 0);
  EXPECT_NEAR(r["sign_test_p"].get<double>(), 0.5, 1e-12);
  EXPECT_EQ(r["drc_successes"].get<int>(), 2);
  EXPECT_EQ(r["absolute_successes"].get<int>(), 4);
  EXPECT_EQ(r["success_paired"]["only_absolute"].get<int>(), 2);
  EXPECT_EQ(r["drc_failures"]["stem_tear"].get<int>(), 2);
  const json& cell = pooled["sweep"]["x1 h3.0 s"];
  EXPECT_EQ(cell["scenes"].get<int>(), 2);
  EXPECT_NEAR(cell["ratio"].get<double>(), 0.5, 1e-12);
}

TEST(SummarizeRunsTest, OldFilesPoolDerivedCountsWithoutPairs) {
  json old = ResultsOf(1, 0.6, 0.8, 0.1, 0.2);
  old["tasks"]["harvest"]["success"][0]["full_success_fraction"] = 0.5;
  old["tasks"]["harvest"]["success"][1]["full_success_fraction"] = 0.75;
  const json pooled = SummarizeRuns({old, old})["tasks"]["harvest"]["pooled"];
  EXPECT_EQ(pooled["success"]["0"]["successes"].get<int>(), 20);
  EXPECT_EQ(pooled["success"]["1"]["successes"].get<int>(), 30);
  EXPECT_FALSE(pooled["last_vs_round0"].contains("paired"));
  EXPECT_TRUE(pooled["last_vs_round0"].contains("fisher_p"));
  EXPECT_FALSE(pooled.contains("ablation"));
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
  // Without counted full successes the pooled columns are blank; the paper's column sits next to
  // them, the mean score after.
  EXPECT_NE(md.find("| 0 | — | — | 0.15 | 0.30 ± 0.14 |"), std::string::npos) << md;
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

TEST(WriteSummaryTest, WritesThePooledTables) {
  const fs::path root =
      fs::temp_directory_path() / ("drc-summary-pooled-" + std::to_string(getpid()));
  fs::create_directories(root / "s1");
  fs::create_directories(root / "s2");
  std::ofstream(root / "s1" / "results.json") << NewResultsOf(1).dump();
  std::ofstream(root / "s2" / "results.json") << NewResultsOf(2).dump();
  ASSERT_TRUE(
      WriteSummary({(root / "s1").string(), (root / "s2").string()}, (root / "out").string()).ok());
  const std::string md = ReadFile(root / "out" / "summary.md");
  // The per-round table: pooled full successes and their rate beside the paper's success rate,
  // the mean score after it, each column saying which it is.
  EXPECT_NE(md.find("| round | full successes (score 1), pooled | full-success rate [Wilson 95 %] "
                    "| paper's success rate | mean score |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| 0 | 15/40 | 0.38 [0.24, 0.53] | 0.15 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 1 | 31/40 | 0.78 [0.62, 0.88] |  |"), std::string::npos) << md;
  EXPECT_NE(md.find("The paper's column is its success rate (full successes / trials)"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| 0 | 2 | 15/40 | [0.24, 0.53] | 0.47 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 1 | 2 | 31/40 | [0.62, 0.88] |"), std::string::npos) << md;
  EXPECT_NE(md.find("on 40 scenes of 2 runs"), std::string::npos) << md;
  EXPECT_NE(md.find("both 11, only round 0 4, only round 1 20, neither 5; McNemar exact "
                    "two-sided p = 0.0015"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("Fisher exact two-sided p = 0.00059"), std::string::npos) << md;
  EXPECT_NE(md.find("| interventions | 2 | 20 | 14/40 | [0.22, 0.50] | 0.35 | 7 / 6, p = 1.0 |"),
            std::string::npos)
      << md;
  const json summary = json::parse(ReadFile(root / "out" / "summary.json"));
  EXPECT_EQ(summary["tasks"]["harvest"]["pooled"]["success"]["1"]["successes"].get<int>(), 31);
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

TEST(WriteReportTest, CountsIntervalsAndPairedTests) {
  const fs::path dir = fs::temp_directory_path() / ("drc-report-new-" + std::to_string(getpid()));
  fs::create_directories(dir);
  ASSERT_TRUE(WriteReport(NewResultsOf(1), dir.string()).ok());
  const std::string md = ReadFile(dir / "report.md");
  // 5/20: Wilson [0.112, 0.469]; 13/20: [0.433, 0.819].
  EXPECT_NE(md.find("| round | policy | full successes (score 1) | full-success rate [Wilson 95 "
                    "%] | paper's success rate | mean score |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| 0 | v1 | 5/20 | 0.25 [0.11, 0.47] | 0.15 | 0.45 |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| 1 | v2 | 13/20 | 0.65 [0.43, 0.82] |  | 0.65 |"), std::string::npos) << md;
  EXPECT_NE(md.find("compare it with the full-success rate, not with the mean score"),
            std::string::npos)
      << md;
  // 16 discordant pairs, 4 against round 1: p = 2 * P(X <= 4 | n = 16, 0.5) = 0.0768.
  EXPECT_NE(md.find("round 1 against round 0 on the 20 scenes both evaluated (success = score 1): "
                    "both 1, only round 0 4, only round 1 12, neither 3; McNemar exact two-sided "
                    "p = 0.077."),
            std::string::npos)
      << md;
  // 9/20: [0.26, 0.66]; against round 0 2 / 6 discordant, p = 0.289.
  EXPECT_NE(md.find("| interventions | held and decaying steps | 10 | 9/20 | [0.26, 0.66] | 0.45 | "
                    "2 / 6, p = 0.29 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("The main protocol's rounds used `interventions`."), std::string::npos) << md;
  // Five shared scenes: corrected 3.5 / 5, alone 1.5 / 5; 3 better, 1 same, 1 worse.
  EXPECT_NE(md.find("| 0 | drc | 5 | 0.70 | 0.30 | 3 / 1 / 1 | 0.50 |"), std::string::npos) << md;
  fs::remove_all(dir);
}

TEST(WriteReportTest, OldFilesStillGiveEveryTable) {
  const fs::path dir = fs::temp_directory_path() / ("drc-report-old-" + std::to_string(getpid()));
  fs::create_directories(dir);
  json results = ResultsOf(1, 0.2, 0.6, 0.1, 0.2);
  results["options"]["arms"] = 3;
  results["tasks"]["harvest"]["success"][1]["full_success_fraction"] = 0.55;
  ASSERT_TRUE(WriteReport(results, dir.string()).ok());
  const std::string md = ReadFile(dir / "report.md");
  // Without successes or full_success_fraction the count is unknown; with the fraction it is
  // derived.
  EXPECT_NE(md.find("| 0 | v1 | — | — | 0.15 | 0.20 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 1 | v2 | 11/20 | 0.55 [0.34, 0.74] |  | 0.60 |"), std::string::npos) << md;
  EXPECT_EQ(md.find("Paired exact test"), std::string::npos) << md;
  EXPECT_EQ(md.find("Ablation"), std::string::npos) << md;
  EXPECT_EQ(md.find("without an operator"), std::string::npos) << md;
  EXPECT_NE(md.find("0.50 (paper ~0.70)"), std::string::npos) << md;
  fs::remove_all(dir);
}

// A drc-console expert summary as operate.cc writes it: per-arm load, every episode and the
// expert's configuration (several kB in a real run).
json ExpertSummaryOf(const std::string& method) {
  json summary = {{"method", method}, {"input", "sim-expert"}, {"time_scale", 10.0}};
  for (int i = 0; i < 12; ++i) {
    summary["episodes"].push_back(
        {{"arm_id", "harvest-" + std::to_string(i % 3 + 1)},
         {"episode_id", "harvest-1-b729113486e56865-" + std::to_string(i)},
         {"score", 0.5},
         {"step_count", 161}});
  }
  summary["arms"]["harvest-1"] = {
      {"episodes", 4},
      {"mean_score", 0.125},
      {"pedal_held_sim_s", 60.1},
      {"presses", 10},
      {"waiting_sim_s", 46.2},
      {"pedal_held_sim_s_by_phase", {{"approach", 44.4}, {"grasp", 15.7}}}};
  summary["arms"]["harvest-2"] = {
      {"episodes", 4}, {"pedal_held_sim_s", 90.2}, {"presses", 8}, {"waiting_sim_s", 47.8}};
  summary["expert"] = {{"idle_sim_s", 18.0},
                       {"switching_sim_s", 27.75},
                       {"config", {{"reaction_delay_s", 0.3}, {"tolerance_m", 0.003}}}};
  return summary;
}

TEST(WriteReportTest, MultiArmTableShowsTheExpertsNumbersNotItsJson) {
  const fs::path dir = fs::temp_directory_path() / ("drc-report-multi-" + std::to_string(getpid()));
  fs::create_directories(dir);
  json results = NewResultsOf(1);
  json& multi = results["tasks"]["harvest"]["multi_arm"];
  multi["drc"] = {{"success", {{"trials", 12}, {"successes", 3}, {"mean_score", 0.4}}},
                  {"intervention", {{"from_steps_mean", 0.2056}}},
                  {"expert", ExpertSummaryOf("drc")}};
  // An older file: full successes as a fraction, and an expert summary without its load.
  multi["absolute"] = {
      {"success", {{"trials", 12}, {"full_success_fraction", 0.5}, {"mean_score", 0.6}}},
      {"intervention", {{"from_steps_mean", 0.184}}},
      {"expert", json::object()}};
  ASSERT_TRUE(WriteReport(results, dir.string()).ok());
  const std::string md = ReadFile(dir / "report.md");
  EXPECT_NE(md.find("### One expert, 3 arms"), std::string::npos) << md;
  EXPECT_NE(md.find("| method | episodes | full successes (score 1) | mean score | intervention "
                    "rate | pedal held s | presses | arms waiting s | expert switching s |"),
            std::string::npos)
      << md;
  // Pedal 60.1 + 90.2 s, presses 10 + 8, waiting 46.2 + 47.8 s, switching 27.75 s.
  EXPECT_NE(md.find("| drc | 12 | 3/12 | 0.40 | 0.206 | 150.3 | 18 | 94.0 | 27.8 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| absolute | 12 | 6/12 | 0.60 | 0.184 | — | — | — | — |"), std::string::npos)
      << md;
  // Nothing of the summary's JSON reaches the section (the protocol line above it is JSON).
  const size_t start = md.find("### One expert");
  ASSERT_NE(start, std::string::npos);
  const std::string section = md.substr(start, md.find("## Plots") - start);
  for (const char* blob : {"episode_id", "reaction_delay_s", "sim-expert", "`{", "\"arms\""}) {
    EXPECT_EQ(section.find(blob), std::string::npos) << blob << "\n" << section;
  }
  fs::remove_all(dir);
}

TEST(WriteReportTest, SuccessPlotIsTheFullSuccessRateWithWilsonBarsAndThePapersRates) {
  const fs::path dir = fs::temp_directory_path() / ("drc-report-plot-" + std::to_string(getpid()));
  fs::create_directories(dir);
  ASSERT_TRUE(WriteReport(NewResultsOf(1), dir.string()).ok());
  const std::string script = ReadFile(dir / "plots.gp");
  // Round 0: 5/20 full successes, its Wilson interval in the data file.
  const std::vector<std::string> row = FieldsOf(ReadFile(dir / "success.dat"), "harvest 0 ");
  ASSERT_EQ(row.size(), 7u) << ReadFile(dir / "success.dat");
  EXPECT_EQ(row[2], "5");
  EXPECT_EQ(row[3], "20");
  EXPECT_NEAR(std::stod(row[4]), 0.25, 1e-9);
  const Interval wilson = WilsonInterval(5, 20);
  EXPECT_NEAR(std::stod(row[5]), wilson.low, 1e-5);
  EXPECT_NEAR(std::stod(row[6]), wilson.high, 1e-5);
  EXPECT_NE(script.find("set ylabel 'full successes / trials'"), std::string::npos) << script;
  EXPECT_NE(script.find("Wilson 95 % interval"), std::string::npos) << script;
  EXPECT_NE(script.find("using ($2+0.00):(strcol(1) eq 'harvest' ? $5 : NaN):6:7 with yerrorbars"),
            std::string::npos)
      << script;
  EXPECT_NE(script.find("$paper << EOD\nharvest 0 0.15\nharvest 3 0.9\nEOD\n"), std::string::npos)
      << script;
  EXPECT_NE(script.find("title 'harvest, paper'"), std::string::npos) << script;
  EXPECT_EQ(script.find("'mean score'"), std::string::npos) << script;
  // The intervention plot: DRC and absolute in their colours, the paper's ratio drawn.
  EXPECT_NE(script.find("with boxes lc rgb '#0072B2' title 'DRC'"), std::string::npos) << script;
  EXPECT_NE(script.find("with boxes lc rgb '#E69F00' title 'absolute'"), std::string::npos)
      << script;
  EXPECT_NE(script.find("0.70*$5"), std::string::npos) << script;
  EXPECT_GT(fs::file_size(dir / "success.png"), 1000u);
  EXPECT_GT(fs::file_size(dir / "intervention.png"), 1000u);
  fs::remove_all(dir);
}

TEST(WriteSummaryTest, PlotsOnePanelPerTaskColouredByMethodWithThePapersFigures) {
  const fs::path root =
      fs::temp_directory_path() / ("drc-summary-plots-" + std::to_string(getpid()));
  std::vector<std::string> dirs;
  for (int run : {1, 2}) {
    json results = NewResultsOf(run);
    results["tasks"]["wipe"] = results["tasks"]["harvest"];
    const fs::path dir = root / ("s" + std::to_string(run));
    fs::create_directories(dir);
    std::ofstream(dir / "results.json") << results.dump();
    dirs.push_back(dir.string());
  }
  ASSERT_TRUE(WriteSummary(dirs, (root / "out").string()).ok());
  const std::string script = ReadFile(root / "out" / "summary_plots.gp");
  // Intervention: a panel per task named by it, DRC and absolute the same colour in each, the
  // paper's DRC = 0.70 x absolute drawn in each and named in the key.
  EXPECT_NE(script.find("set multiplot layout 1,2"), std::string::npos) << script;
  EXPECT_NE(script.find("set title 'harvest'"), std::string::npos) << script;
  EXPECT_NE(script.find("set title 'wipe'"), std::string::npos) << script;
  EXPECT_EQ(Count(script, "with boxes lc rgb '#0072B2' title 'DRC'"), 2) << script;
  EXPECT_EQ(Count(script, "with boxes lc rgb '#E69F00' title 'absolute'"), 2) << script;
  EXPECT_EQ(Count(script, "? 0.70*$5 : NaN"), 2) << script;
  EXPECT_NE(script.find("title 'paper: DRC = 0.70 × absolute'"), std::string::npos) << script;
  // DRC 0.1, absolute 0.2 in both runs: the ratio 0.5 is written for the label above the bars.
  EXPECT_EQ(FieldsOf(ReadFile(root / "out" / "summary_intervention.dat"), "wipe 0 "),
            (std::vector<std::string>{"wipe", "0", "0.1", "0", "0.2", "0", "0.5"}));
  // Success: the pooled full-success rate with Wilson bars, the tasks offset either side of the
  // round, rounds 0..3 on the axis, the paper's rates of both tasks as reference points.
  EXPECT_NE(script.find("set ylabel 'full successes / trials'"), std::string::npos) << script;
  EXPECT_NE(script.find("set xrange [-0.5:3.5]\nset xtics 0,1,3\n"), std::string::npos) << script;
  EXPECT_NE(script.find("using ($2-0.07):(strcol(1) eq 'harvest' ? $5 : NaN):6:7 with yerrorbars"),
            std::string::npos)
      << script;
  EXPECT_NE(script.find("using ($2+0.07):(strcol(1) eq 'wipe' ? $5 : NaN):6:7 with yerrorbars"),
            std::string::npos)
      << script;
  EXPECT_NE(
      script.find("$paper << EOD\nharvest 0 0.15\nharvest 3 0.9\nwipe 0 0.3\nwipe 3 0.8\nEOD"),
      std::string::npos)
      << script;
  EXPECT_NE(script.find("pooled over 2 seeds"), std::string::npos) << script;
  const std::vector<std::string> row =
      FieldsOf(ReadFile(root / "out" / "summary_success.dat"), "harvest 1 ");
  ASSERT_EQ(row.size(), 7u);
  EXPECT_EQ(row[2], "31");
  EXPECT_EQ(row[3], "40");
  const Interval wilson = WilsonInterval(31, 40);
  EXPECT_NEAR(std::stod(row[5]), wilson.low, 1e-5);
  EXPECT_NEAR(std::stod(row[6]), wilson.high, 1e-5);
  for (const char* png : {"summary_intervention.png", "summary_success.png"}) {
    EXPECT_GT(fs::file_size(root / "out" / png), 1000u) << png;
  }
  fs::remove_all(root);
}

TEST(SummarizeRunsTest, TestsTheInterventionRateTrendOverEveryCorrectedEpisode) {
  // Two runs whose DRC rates fall from round to round (0.5s, then 0.3s, then 0.1s) and whose
  // absolute rates do not change; one run alone has too few episodes to show it.
  std::vector<json> runs;
  for (int seed : {1, 2}) {
    json run = ResultsOf(seed, 0.5, 0.5, 0.1, 0.1);
    json& rows = run["tasks"]["harvest"]["intervention"];
    rows = json::array();
    for (int round : {0, 1, 2}) {
      const double level = 0.5 - 0.2 * round;
      rows.push_back({{"round", round},
                      {"method", "drc"},
                      {"rates", {level + 0.01 * seed, level + 0.02, level - 0.03, level + 0.04}}});
      rows.push_back({{"round", round},
                      {"method", "absolute"},
                      {"rates", {0.2, 0.1, 0.3, 0.2 + 0.01 * seed}}});
    }
    runs.push_back(run);
  }
  const json trend = SummarizeRuns(runs)["tasks"]["harvest"]["pooled"]["intervention_trend"];
  const json& drc = trend["drc"];
  ASSERT_EQ(drc["rounds"].size(), 3u);
  EXPECT_EQ(drc["rounds"][0]["episodes"].get<int>(), 8);
  EXPECT_NEAR(drc["rounds"][2]["mean"].get<double>(), 0.1 + 0.01125, 1e-12);
  EXPECT_LT(drc["trend"]["j"].get<double>(), drc["trend"]["expected_j"].get<double>());
  EXPECT_LT(drc["trend"]["p"].get<double>(), 0.001);
  ASSERT_EQ(drc["adjacent"].size(), 2u);
  EXPECT_EQ(drc["adjacent"][1]["from"].get<int>(), 1);
  EXPECT_EQ(drc["adjacent"][1]["to"].get<int>(), 2);
  EXPECT_LT(drc["adjacent"][1]["p"].get<double>(), 0.01);
  EXPECT_GT(trend["absolute"]["trend"]["p"].get<double>(), 0.2);
  // The report's paragraph says which way each goes.
  const std::string text = InterventionTrendText(trend);
  EXPECT_NE(text.find("| drc | 0.511 (8) → 0.311 (8) → 0.111 (8) | 0→1 falls"), std::string::npos)
      << text;
}

}  // namespace
}  // namespace drc::experiment
