#ifndef DRC_EXPERIMENT_REPORT_H_
#define DRC_EXPERIMENT_REPORT_H_

// The experiment's outputs: results.json as written, report.md with the paper's figures beside
// ours, and the plots (gnuplot, PNG).

#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/status.h"

namespace drc::experiment {

// The numbers the paper reports, as read from its text (figures are approximate readings).
nlohmann::json PaperFigures();

void WriteJson(const nlohmann::json& value, const std::string& path);

// Writes report.md and intervention.png, success.png, transfer.png into out_dir. Plots need
// gnuplot; without it the report says so and the tables are still written.
absl::Status WriteReport(const nlohmann::json& results, const std::string& out_dir);

}  // namespace drc::experiment

#endif  // DRC_EXPERIMENT_REPORT_H_
