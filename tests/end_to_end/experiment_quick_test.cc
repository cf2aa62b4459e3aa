// The main job's smoke test: `drc-experiment --quick` with every real process on 127.0.0.1.
// Checks that every phase completed, results.json has every field, the plots are PNGs, the
// database agrees with the report (each intervention rate recomputed here with SQL from the
// stored steps equals the one in results.json), and that a second run of the same seed gives
// the same results.json apart from wall-clock durations (the lockstep clock).
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/child_process.h"
#include "tests/end_to_end/test_dir.h"

namespace drc::e2e {
namespace {

using json = nlohmann::json;

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

bool IsPng(const fs::path& path) {
  const std::string bytes = ReadAll(path);
  return bytes.size() > 100 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

// Per-episode pedal-held fraction of the stored steps, averaged over the episodes with `label`.
double InterventionFromDatabase(sqlite3* db, const std::string& label, int* episodes) {
  const char* sql =
      "SELECT AVG(rate), COUNT(*) FROM (SELECT AVG(s.pedal) AS rate FROM steps s JOIN episodes e "
      "ON e.episode_id = s.episode_id WHERE e.label = ? GROUP BY s.episode_id)";
  sqlite3_stmt* statement = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql, -1, &statement, nullptr), SQLITE_OK);
  sqlite3_bind_text(statement, 1, label.c_str(), -1, SQLITE_TRANSIENT);
  double rate = -1.0;
  if (sqlite3_step(statement) == SQLITE_ROW) {
    rate = sqlite3_column_double(statement, 0);
    *episodes = sqlite3_column_int(statement, 1);
  }
  sqlite3_finalize(statement);
  return rate;
}

// Runs `drc-experiment --quick --seed 5` (lockstep, the default clock) into `out`.
void RunQuick(const fs::path& out) {
  fs::remove_all(out);
  absl::StatusOr<ChildProcess> run = ChildProcess::Start(
      // The paper's policy; the full run defaults to the MLP (see protocol.h).
      {DRC_EXPERIMENT_BINARY, "--quick", "--seed", "5", "--model", "diffusion", "--out",
       out.string(), "--build-dir", DRC_BUILD_DIR},
      out.string() + ".log");
  ASSERT_TRUE(run.ok()) << run.status();
  const int code = run->Wait();
  ASSERT_EQ(code, 0) << "drc-experiment failed; log: " << run->log_path() << "\n"
                     << ReadAll(run->log_path()).substr(0, 20000);
}

// results.json without what may differ between two runs of one seed: wall-clock durations,
// and episode ids (they carry each arm process's random boot id, so that a restart is never
// taken for a reconnect).
json WithoutWallClock(json value) {
  if (value.is_object()) {
    json out = json::object();
    for (auto& [key, item] : value.items()) {
      if (key == "duration_s" || key == "wall_s" || key == "train_seconds" || key == "episode_id") {
        continue;
      }
      out[key] = WithoutWallClock(item);
    }
    return out;
  }
  if (value.is_array()) {
    json out = json::array();
    for (json& item : value) out.push_back(WithoutWallClock(item));
    return out;
  }
  return value;
}

// Equal, with floating-point numbers equal to 1e-12 relative: the server's SQL averages add
// the rows in the order they were stored, which follows how the arms' uploads interleaved.
bool SameResults(const json& a, const json& b) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    return std::abs(x - y) <= 1e-12 * std::max({1.0, std::abs(x), std::abs(y)});
  }
  if (a.type() != b.type() || a.size() != b.size()) return false;
  if (a.is_object()) {
    for (auto& [key, item] : a.items()) {
      if (!b.contains(key) || !SameResults(item, b[key])) return false;
    }
    return true;
  }
  if (a.is_array()) {
    for (size_t i = 0; i < a.size(); ++i) {
      if (!SameResults(a[i], b[i])) return false;
    }
    return true;
  }
  return a == b;
}

TEST(ExperimentQuickTest, RunsEveryPhaseAndTheDatabaseAgreesWithTheReport) {
  const fs::path out =
      fs::temp_directory_path() / ("drc_experiment_quick_" + std::to_string(::getpid()));
  RunQuick(out);
  if (HasFatalFailure()) return;

  const json results = json::parse(ReadAll(out / "results.json"));
  EXPECT_EQ(results["options"]["clock"], "lockstep");
  ASSERT_TRUE(results.contains("options"));
  ASSERT_TRUE(results.contains("paper"));
  ASSERT_TRUE(results.contains("duration_s"));
  for (const char* task : {"harvest", "wipe"}) {
    SCOPED_TRACE(task);
    const json& t = results["tasks"][task];
    for (const char* field :
         {"demonstrations", "policies", "success", "intervention", "multi_arm", "ablation"}) {
      EXPECT_TRUE(t.contains(field)) << field;
    }
    // Pretraining, six ablation policies and one update in --quick (harvest: two transfers).
    EXPECT_EQ(t["policies"].size(), std::string(task) == "harvest" ? 10u : 8u);
    // Pretraining sees demonstrations only, of this task (wipe once got harvest's corrections).
    EXPECT_EQ(t["policies"][0]["corrected_episodes"].get<int>(), 0);
    EXPECT_EQ(t["success"].size(), 2u);
    // Every evaluation runs on the same scenes.
    EXPECT_EQ(t["success"][0]["scores_by_scene"].size(), t["success"][1]["scores_by_scene"].size());
    for (const auto& [scene, score] : t["success"][0]["scores_by_scene"].items()) {
      EXPECT_TRUE(t["success"][1]["scores_by_scene"].contains(scene)) << scene;
    }
    EXPECT_EQ(t["intervention"].size(), 2u);  // DRC and absolute in round 0
    // Every evaluation and corrected phase counts why its episodes failed, and the corrected
    // ones their intervention steps per scene (the DRC/absolute pairing).
    EXPECT_TRUE(t["success"][0]["failures"].is_object());
    for (const json& row : t["intervention"]) {
      EXPECT_TRUE(row["failures"].is_object()) << row["label"];
      EXPECT_EQ(row["intervention_steps_by_scene"].size(), row["scores_by_scene"].size())
          << row["label"];
    }
    // DRC, absolute and the policy alone ran on the same correction scenes.
    EXPECT_EQ(t["intervention"][0]["scores_by_scene"].size(),
              t["intervention"][0]["uncorrected"]["scores_by_scene"].size());
    for (const auto& [scene, score] : t["intervention"][0]["scores_by_scene"].items()) {
      EXPECT_TRUE(t["intervention"][1]["scores_by_scene"].contains(scene)) << scene;
      EXPECT_TRUE(t["intervention"][0]["uncorrected"]["scores_by_scene"].contains(scene)) << scene;
    }
    ASSERT_EQ(t["ablation"].size(), 6u);
    for (const json& mode : t["ablation"]) {
      EXPECT_EQ(mode["success"]["trials"], t["success"][0]["trials"]) << mode["mode"];
    }
    // Demos-only learns from no corrections; the main update from the DRC episodes only.
    EXPECT_EQ(t["ablation"][0]["corrected_episodes"].get<int>(), 0);
    EXPECT_TRUE(t["multi_arm"].contains("drc"));
    EXPECT_TRUE(t["multi_arm"].contains("absolute"));
  }
  EXPECT_TRUE(results["tasks"]["harvest"].contains("transfer"));

  for (const char* plot : {"intervention.png", "success.png", "transfer.png"}) {
    EXPECT_TRUE(IsPng(out / plot)) << plot;
  }
  EXPECT_NE(ReadAll(out / "report.md").find("Intervention rate"), std::string::npos);

  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2((out / "drc.db").c_str(), &db, SQLITE_OPEN_READONLY, nullptr),
            SQLITE_OK);
  for (const char* task : {"harvest", "wipe"}) {
    for (const json& row : results["tasks"][task]["intervention"]) {
      int episodes = 0;
      const double rate = InterventionFromDatabase(db, row["label"].get<std::string>(), &episodes);
      EXPECT_EQ(episodes, row["episodes"].get<int>()) << row["label"];
      EXPECT_NEAR(rate, row["from_steps_mean"].get<double>(), 1e-9) << row["label"];
      // The server's statistics agree with the steps; a row of episodes without them is a bug.
      if (episodes > 0) {
        ASSERT_TRUE(row.contains("server_mean")) << row["label"];
        EXPECT_NEAR(rate, row["server_mean"].get<double>(), 1e-9) << row["label"];
      }
    }
  }
  // Every ended simulated episode that did not fully succeed has a failure cause.
  sqlite3_stmt* unexplained = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db,
                               "SELECT COUNT(*) FROM episodes WHERE ended = 1 AND score < 1 AND "
                               "outcome != 'aborted' AND failure = ''",
                               -1, &unexplained, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(unexplained), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(unexplained, 0), 0);
  sqlite3_finalize(unexplained);
  sqlite3_close(db);

  // The spread over runs, here over this one run.
  absl::StatusOr<ChildProcess> summary = ChildProcess::Start(
      {DRC_EXPERIMENT_BINARY, "--summarize", out.string(), "--out", (out / "summary").string()},
      (out / "summary.log").string());
  ASSERT_TRUE(summary.ok()) << summary.status();
  ASSERT_EQ(summary->Wait(), 0) << ReadAll(out / "summary.log");
  const std::string summary_md = ReadAll(out / "summary" / "summary.md");
  EXPECT_NE(summary_md.find("## harvest"), std::string::npos) << summary_md;
  EXPECT_NE(summary_md.find("## wipe"), std::string::npos) << summary_md;
  EXPECT_NE(summary_md.find("DRC against absolute, pooled over runs"), std::string::npos)
      << summary_md;
  EXPECT_TRUE(IsPng(out / "summary" / "summary_intervention.png"));

  // The simulator replays every stored episode from its scene seed and executed targets to the
  // stored outcome (drc-sim-replay exits 3 when one diverges), with --quick's 30 s episodes.
  ASSERT_EQ(results["options"]["episode_time_limit_s"], 30.0);
  for (const char* task : {"harvest", "wipe"}) {
    const fs::path log = out / (std::string("replay-") + task + ".log");
    absl::StatusOr<ChildProcess> replay =
        ChildProcess::Start({std::string(DRC_BUILD_DIR) + "/arm_agent/sim/drc-sim-replay", "--db",
                             (out / "drc.db").string(), "--task", task, "--time-limit-s", "30"},
                            log.string());
    ASSERT_TRUE(replay.ok()) << replay.status();
    const int code = replay->Wait();
    const std::string text = ReadAll(log);
    EXPECT_EQ(code, 0) << text.substr(text.size() > 4000 ? text.size() - 4000 : 0);
    EXPECT_NE(text.find(" 0 diverged"), std::string::npos) << task;
  }

  // The same seed again, in lockstep: the same results, whatever the machine's load did.
  const fs::path again = out.string() + "_again";
  RunQuick(again);
  if (HasFatalFailure()) return;
  const json repeated = json::parse(ReadAll(again / "results.json"));
  const json first = WithoutWallClock(results);
  const json second = WithoutWallClock(repeated);
  EXPECT_TRUE(SameResults(first, second))
      << "differences (RFC 6902 patch from the first run to the second):\n"
      << json::diff(first, second).dump(1).substr(0, 8000);
  fs::remove_all(out);
  fs::remove_all(again);
}

}  // namespace
}  // namespace drc::e2e
