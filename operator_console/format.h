#ifndef DRC_OPERATOR_CONSOLE_FORMAT_H_
#define DRC_OPERATOR_CONSOLE_FORMAT_H_

// What the query commands print: aligned text tables for people, and JSON (nlohmann) for
// scripts. JSON keys are the proto field names; enums are the console's words (names.h);
// lengths stay in metres and times in the proto's units, so scripts need no unit guessing.
// Pure functions of their arguments.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "drc/v1/episodes.pb.h"
#include "drc/v1/operator.pb.h"
#include "drc/v1/policies.pb.h"
#include "drc/v1/training.pb.h"

namespace drc::console {

// Columns padded to their widest cell, separated by two spaces, one header line.
class Table {
 public:
  explicit Table(std::vector<std::string> headers) : headers_(std::move(headers)) {}
  // A row with fewer cells than headers is padded with empty cells.
  void AddRow(std::vector<std::string> cells);
  std::string Render() const;
  size_t rows() const { return rows_.size(); }

 private:
  std::vector<std::string> headers_;
  std::vector<std::vector<std::string>> rows_;
};

// "0.123 ± 0.045" (three decimals).
std::string MeanStd(double mean, double std);
// A score, "-" while running (negative).
std::string ScoreText(double score);

// The correction parameters an arm runs with: what its telemetry reports, else (an arm that
// does not report them) the server's record of what was last set, which may be all zero.
const v1::ArmParameters& ReportedParameters(const v1::ArmState& arm);
// The running episode's intervention rate as the arm counts it (held steps / steps; 0 before its
// first step or between episodes).
double EpisodeInterventionRate(const v1::Telemetry& telemetry);

nlohmann::json ArmJson(const v1::ArmState& arm);
nlohmann::json ArmsJson(const std::vector<v1::ArmState>& arms);
std::string ArmsTable(const std::vector<v1::ArmState>& arms);

nlohmann::json EpisodeJson(const v1::EpisodeSummary& episode);
nlohmann::json EpisodesJson(const std::vector<v1::EpisodeSummary>& episodes);
std::string EpisodesTable(const std::vector<v1::EpisodeSummary>& episodes);

// One episode; with `with_steps` each step as well (all StepRecord fields, proto JSON names).
nlohmann::json EpisodeDetailJson(const v1::GetEpisodeResponse& response, bool with_steps);
std::string EpisodeDetailText(const v1::GetEpisodeResponse& response, bool with_steps);

nlohmann::json StatsJson(const v1::GetStatsResponse& stats);
// Two tables: intervention rate per (task, round, method) and success per (task, policy
// version, object).
std::string StatsText(const v1::GetStatsResponse& stats);

nlohmann::json JobJson(const v1::TrainingJob& job);
std::string JobsTable(const std::vector<v1::TrainingJob>& jobs);
// One line for a job's progress while waiting: "job j1 running epoch 10/500 loss 0.0123 ...".
std::string JobLine(const v1::TrainingJob& job);

nlohmann::json PoliciesJson(const v1::ListPoliciesResponse& policies);
std::string PoliciesText(const v1::ListPoliciesResponse& policies);

// A deploy or rollback: the arms it was pushed to now (`response`), and of the arms asked for
// (`requested`; empty = every arm of the policy's task) those not connected, which get the
// version when they reconnect ("waiting_for_reconnect").
nlohmann::json DeployJson(const v1::DeployResponse& response,
                          const std::vector<std::string>& requested);
std::string DeployText(const std::string& what, const v1::DeployResponse& response,
                       const std::vector<std::string>& requested);

}  // namespace drc::console

#endif  // DRC_OPERATOR_CONSOLE_FORMAT_H_
