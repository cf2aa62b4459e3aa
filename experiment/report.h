#ifndef DRC_EXPERIMENT_REPORT_H_
#define DRC_EXPERIMENT_REPORT_H_

// The experiment's outputs: results.json as written, report.md with the paper's figures beside
// ours, and the plots (gnuplot, PNG).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace drc::experiment {

// The numbers the paper reports, as read from its text (figures are approximate readings).
nlohmann::json PaperFigures();

void WriteJson(const nlohmann::json& value, const std::string& path);

// Writes report.md and intervention.png, success.png, transfer.png into out_dir. Plots need
// gnuplot; without it the report says so and the tables are still written. intervention.png has
// one panel per task, DRC and absolute in the same colours in every plot, the paper's DRC /
// absolute ratio drawn; success.png is the full-success rate (full successes / trials) with its
// Wilson 95 % interval per round beside the paper's success rates.
absl::Status WriteReport(const nlohmann::json& results, const std::string& out_dir);

// The spread over runs (seeds) of the headline numbers: for each task and round, success,
// intervention rate of DRC and of absolute, their ratio per run, and how the corrected
// episodes scored; transfer and the multi-arm comparison. Each statistic is
// {"mean", "std" (sample, 0 for one run), "n", "values"}. `runs` are results.json documents.
nlohmann::json SummarizeRuns(const std::vector<nlohmann::json>& runs);

// SummarizeRuns' pooled "intervention_trend" of a task (every corrected episode's intervention
// rate by round and method, the Jonckheere–Terpstra trend over the rounds and the Mann–Whitney
// test of each round against the one before) as the paragraph and table report.md and
// summary.md print; "" when it is empty.
std::string InterventionTrendText(const nlohmann::json& trend);

// Reads <dir>/results.json of every run directory and writes summary.json, summary.md and
// summary_intervention.png / summary_success.png (gnuplot, as WriteReport's, the success rate
// pooled over the runs) into out_dir. NOT_FOUND or
// INVALID_ARGUMENT naming the file when a run's results are missing or unreadable.
absl::Status WriteSummary(const std::vector<std::string>& run_dirs, const std::string& out_dir);

}  // namespace drc::experiment

#endif  // DRC_EXPERIMENT_REPORT_H_
