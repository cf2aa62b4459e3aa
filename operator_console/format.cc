#include "operator_console/format.h"

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <ctime>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/stats.h"
#include "operator_console/names.h"

namespace drc::console {
namespace {

using nlohmann::json;

// Terminal columns of a UTF-8 string (every code point one column: enough for "±" and "—").
size_t DisplayWidth(const std::string& text) {
  size_t width = 0;
  for (unsigned char c : text) {
    if ((c & 0xC0) != 0x80) ++width;
  }
  return width;
}

std::string Fixed(double value, int decimals) { return absl::StrFormat("%.*f", decimals, value); }

std::string Millimetres(double metres) { return absl::StrFormat("%.1f", metres * 1000.0); }

std::string UtcTime(int64_t stamp_ns) {
  if (stamp_ns <= 0) return "-";
  const std::time_t seconds = static_cast<std::time_t>(stamp_ns / 1000000000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%d %H:%M:%S", &tm);
  return text;
}

std::string OrDash(const std::string& text) { return text.empty() ? "-" : text; }

json PoseJson(const v1::Pose& pose) {
  return json{{"x_m", pose.x_m()}, {"y_m", pose.y_m()}, {"z_m", pose.z_m()}, {"qw", pose.qw()},
              {"qx", pose.qx()},   {"qy", pose.qy()},   {"qz", pose.qz()}};
}

json OffsetJson(const v1::Offset6& offset) {
  return json{{"dx_m", offset.dx_m()},     {"dy_m", offset.dy_m()},
              {"dz_m", offset.dz_m()},     {"rx_rad", offset.rx_rad()},
              {"ry_rad", offset.ry_rad()}, {"rz_rad", offset.rz_rad()}};
}

double OffsetNorm(const v1::Offset6& offset) {
  return std::sqrt(offset.dx_m() * offset.dx_m() + offset.dy_m() * offset.dy_m() +
                   offset.dz_m() * offset.dz_m());
}

json MessageJson(const google::protobuf::Message& message) {
  std::string text;
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  if (!google::protobuf::util::MessageToJsonString(message, &text, options).ok()) return json();
  return json::parse(text, nullptr, /*allow_exceptions=*/false);
}

// The full successes behind a SuccessStat's fraction (the server sends the fraction of trials).
int FullSuccesses(const v1::SuccessStat& s) {
  const double full = std::round(s.full_success_fraction() * s.trials());
  return static_cast<int>(std::clamp(full, 0.0, static_cast<double>(s.trials())));
}

}  // namespace

void Table::AddRow(std::vector<std::string> cells) {
  cells.resize(std::max(cells.size(), headers_.size()));
  rows_.push_back(std::move(cells));
}

std::string Table::Render() const {
  std::vector<size_t> widths(headers_.size(), 0);
  for (size_t i = 0; i < headers_.size(); ++i) widths[i] = DisplayWidth(headers_[i]);
  for (const auto& row : rows_) {
    for (size_t i = 0; i < row.size() && i < widths.size(); ++i) {
      widths[i] = std::max(widths[i], DisplayWidth(row[i]));
    }
  }
  std::string out;
  auto line = [&](const std::vector<std::string>& cells) {
    std::string text;
    for (size_t i = 0; i < widths.size(); ++i) {
      const std::string& cell = i < cells.size() ? cells[i] : std::string();
      text += cell;
      if (i + 1 < widths.size()) text.append(widths[i] - DisplayWidth(cell) + 2, ' ');
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    out += text;
    out += '\n';
  };
  line(headers_);
  for (const auto& row : rows_) line(row);
  return out;
}

std::string MeanStd(double mean, double std) { return absl::StrFormat("%.3f ± %.3f", mean, std); }

std::string ScoreText(double score) { return score < 0.0 ? "-" : Fixed(score, 2); }

const v1::ArmParameters& ReportedParameters(const v1::ArmState& arm) {
  return arm.telemetry().has_parameters() ? arm.telemetry().parameters() : arm.parameters();
}

double EpisodeInterventionRate(const v1::Telemetry& telemetry) {
  return telemetry.episode_steps() > 0
             ? static_cast<double>(telemetry.episode_intervention_steps()) /
                   telemetry.episode_steps()
             : 0.0;
}

json ArmJson(const v1::ArmState& arm) {
  const v1::Telemetry& t = arm.telemetry();
  const v1::ArmParameters& parameters = ReportedParameters(arm);
  json out{
      {"arm_id", arm.arm_id()},
      {"backend", arm.backend()},
      {"task", arm.task()},
      {"object", arm.object()},
      {"connected", arm.connected()},
      {"method", MethodName(parameters.method())},
      {"decay_rate", parameters.decay_rate()},
      {"motion_scale", parameters.motion_scale()},
      {"mode", ModeName(t.mode())},
      {"policy_version", arm.policy_version()},
      {"pending_policy_version", arm.pending_policy_version()},
      {"episode_id", t.episode_id()},
      {"episode_step", t.episode_step()},
      {"episode_steps", t.episode_steps()},
      {"episode_intervention_steps", t.episode_intervention_steps()},
      {"intervention_rate", EpisodeInterventionRate(t)},
      {"last_score", t.last_score()},
      {"pedal_held", t.pedal_held()},
      {"offset", OffsetJson(t.offset())},
      {"decay_factor", t.decay_factor()},
      {"needs_attention", arm.needs_attention()},
      {"attention_reasons", json(std::vector<std::string>(arm.attention_reasons().begin(),
                                                          arm.attention_reasons().end()))},
      {"controlled_by", arm.controlled_by()},
      {"round_trip_s", arm.round_trip_s()},
      {"last_seen_ns", arm.last_seen_ns()},
  };
  if (t.has_ground_truth()) {
    const v1::SimGroundTruth& g = t.ground_truth();
    out["ground_truth"] = json{{"phase", g.phase()},
                               {"progress", g.progress()},
                               {"task_error_m", g.task_error_m()},
                               {"failing", g.failing()},
                               {"desired_pose", PoseJson(g.desired_pose())}};
  }
  return out;
}

json ArmsJson(const std::vector<v1::ArmState>& arms) {
  json out = json::array();
  for (const v1::ArmState& arm : arms) out.push_back(ArmJson(arm));
  return out;
}

std::string ArmsTable(const std::vector<v1::ArmState>& arms) {
  Table table({"ARM", "STATE", "TASK", "OBJECT", "MODE", "METHOD", "DECAY", "SCALE", "POLICY",
               "EPISODE", "STEP", "LAST SCORE", "ATTENTION", "CONTROLLED BY", "RTT ms"});
  for (const v1::ArmState& arm : arms) {
    const v1::Telemetry& t = arm.telemetry();
    const v1::ArmParameters& parameters = ReportedParameters(arm);
    std::string policy = OrDash(arm.policy_version());
    if (!arm.pending_policy_version().empty()) {
      policy += " (→" + arm.pending_policy_version() + ")";
    }
    table.AddRow({arm.arm_id(), arm.connected() ? "connected" : "offline", OrDash(arm.task()),
                  OrDash(arm.object()), ModeName(t.mode()), MethodName(parameters.method()),
                  Fixed(parameters.decay_rate(), 3), Fixed(parameters.motion_scale(), 2), policy,
                  OrDash(t.episode_id()),
                  t.episode_id().empty() ? "-" : absl::StrCat(t.episode_step()),
                  ScoreText(t.last_score()), Fixed(arm.needs_attention(), 2),
                  OrDash(arm.controlled_by()), Fixed(arm.round_trip_s() * 1000.0, 1)});
  }
  return table.Render();
}

json EpisodeJson(const v1::EpisodeSummary& e) {
  return json{{"episode_id", e.episode_id()},
              {"arm_id", e.arm_id()},
              {"task", e.task()},
              {"object", e.object()},
              {"policy_version", e.policy_version()},
              {"method", MethodName(e.method())},
              {"decay_rate", e.decay_rate()},
              {"dataset_tag", TagName(e.dataset_tag())},
              {"round", e.round()},
              {"seed", e.seed()},
              {"label", e.label()},
              {"score", e.score()},
              {"outcome", e.outcome()},
              {"failure", e.failure()},
              {"step_count", e.step_count()},
              {"intervention_steps", e.intervention_steps()},
              {"intervention_rate", e.intervention_rate()},
              {"start_ns", e.start_ns()},
              {"end_ns", e.end_ns()},
              {"ended", e.ended()}};
}

json EpisodesJson(const std::vector<v1::EpisodeSummary>& episodes) {
  json out = json::array();
  for (const v1::EpisodeSummary& e : episodes) out.push_back(EpisodeJson(e));
  return out;
}

namespace {

std::string SegmentCounts(const v1::EpisodeSummary& e) {
  return absl::StrCat(e.held_steps(), "/", e.decaying_steps(), "/", e.takeover_steps());
}

}  // namespace

std::string EpisodesTable(const std::vector<v1::EpisodeSummary>& episodes) {
  Table table({"EPISODE", "ARM", "TASK", "OBJECT", "POLICY", "METHOD", "TAG", "ROUND", "SEED",
               "SCORE", "OUTCOME", "MARK", "STEPS", "HELD", "RATE", "HELD/DECAY/TAKEOVER",
               "STARTED (UTC)"});
  for (const v1::EpisodeSummary& e : episodes) {
    table.AddRow({e.episode_id(), e.arm_id(), e.task(), OrDash(e.object()),
                  OrDash(e.policy_version()), MethodName(e.method()), TagName(e.dataset_tag()),
                  absl::StrCat(e.round()), absl::StrCat(e.seed()),
                  e.ended() ? ScoreText(e.score()) : "-",
                  e.ended() ? OrDash(e.outcome()) : "running", OrDash(e.operator_outcome()),
                  absl::StrCat(e.step_count()), absl::StrCat(e.intervention_steps()),
                  Fixed(e.intervention_rate(), 3), SegmentCounts(e), UtcTime(e.start_ns())});
  }
  return table.Render();
}

json EpisodeDetailJson(const v1::GetEpisodeResponse& response, bool with_steps) {
  json out = EpisodeJson(response.episode());
  if (with_steps) {
    json steps = json::array();
    for (int i = 0; i < response.steps_size(); ++i) {
      json step = MessageJson(response.steps(i));
      if (i < response.step_segments_size())
        step["segment"] = SegmentName(response.step_segments(i));
      steps.push_back(std::move(step));
    }
    out["steps"] = std::move(steps);
  }
  return out;
}

std::string EpisodeDetailText(const v1::GetEpisodeResponse& response, bool with_steps) {
  const v1::EpisodeSummary& e = response.episode();
  Table summary({"FIELD", "VALUE"});
  summary.AddRow({"episode", e.episode_id()});
  summary.AddRow({"arm", e.arm_id()});
  summary.AddRow({"task / object", absl::StrCat(e.task(), " / ", OrDash(e.object()))});
  summary.AddRow({"policy", OrDash(e.policy_version())});
  summary.AddRow(
      {"method", absl::StrFormat("%s (decay rate %.3f)", MethodName(e.method()), e.decay_rate())});
  summary.AddRow({"dataset / round", absl::StrCat(TagName(e.dataset_tag()), " / ", e.round())});
  summary.AddRow({"seed", absl::StrCat(e.seed())});
  summary.AddRow({"label", OrDash(e.label())});
  summary.AddRow({"score", e.ended() ? absl::StrCat(ScoreText(e.score()), " (", e.outcome(), ")")
                                     : "running"});
  if (!e.failure().empty()) summary.AddRow({"failure", e.failure()});
  summary.AddRow({"operator mark", e.operator_outcome().empty()
                                       ? "-"
                                       : absl::StrCat(e.operator_outcome(), " (counts as ",
                                                      ScoreText(e.outcome_score()), ")")});
  summary.AddRow(
      {"segments",
       absl::StrFormat("%u held, %u decaying, %u takeover, %u autonomous", e.held_steps(),
                       e.decaying_steps(), e.takeover_steps(),
                       e.step_count() - e.held_steps() - e.decaying_steps() - e.takeover_steps())});
  summary.AddRow({"steps", absl::StrFormat("%u, %u with the pedal held (rate %.3f)", e.step_count(),
                                           e.intervention_steps(), e.intervention_rate())});
  summary.AddRow({"started (UTC)", UtcTime(e.start_ns())});
  summary.AddRow({"ended (UTC)", UtcTime(e.end_ns())});
  std::string out = summary.Render();
  if (with_steps) {
    Table steps({"STEP", "MODE", "SEGMENT", "PEDAL", "OFFSET mm", "DECAY", "EXEC x mm", "EXEC y mm",
                 "EXEC z mm", "GRIP", "POLICY"});
    for (int i = 0; i < response.steps_size(); ++i) {
      const v1::StepRecord& s = response.steps(i);
      const v1::Pose& p = s.executed_action().pose();
      const std::string segment =
          i < response.step_segments_size() ? SegmentName(response.step_segments(i)) : "-";
      steps.AddRow({absl::StrCat(s.step_index()), ModeName(s.mode()), segment,
                    s.pedal_held() ? "held" : "", Millimetres(OffsetNorm(s.offset())),
                    Fixed(s.decay_factor(), 3), Millimetres(p.x_m()), Millimetres(p.y_m()),
                    Millimetres(p.z_m()), Fixed(s.executed_action().gripper_opening(), 2),
                    OrDash(s.policy_version())});
    }
    out += "\n" + steps.Render();
  }
  return out;
}

json StatsJson(const v1::GetStatsResponse& stats) {
  json intervention = json::array();
  for (const v1::InterventionStat& s : stats.intervention()) {
    intervention.push_back(json{{"task", s.task()},
                                {"round", s.round()},
                                {"method", MethodName(s.method())},
                                {"episodes", s.episodes()},
                                {"mean_rate", s.mean_rate()},
                                {"std_rate", s.std_rate()}});
  }
  json success = json::array();
  for (const v1::SuccessStat& s : stats.success()) {
    const int full = FullSuccesses(s);
    const stats::Interval interval = stats::WilsonInterval(full, static_cast<int>(s.trials()));
    success.push_back(json{{"task", s.task()},
                           {"policy_version", s.policy_version()},
                           {"object", s.object()},
                           {"trials", s.trials()},
                           {"mean_score", s.mean_score()},
                           {"full_success_fraction", s.full_success_fraction()},
                           {"full_successes", full},
                           {"full_success_ci95", {interval.low, interval.high}}});
  }
  return json{{"intervention", std::move(intervention)}, {"success", std::move(success)}};
}

std::string StatsText(const v1::GetStatsResponse& stats) {
  Table intervention({"TASK", "ROUND", "METHOD", "EPISODES", "INTERVENTION RATE (mean ± std)"});
  for (const v1::InterventionStat& s : stats.intervention()) {
    intervention.AddRow({s.task(), absl::StrCat(s.round()), MethodName(s.method()),
                         absl::StrCat(s.episodes()), MeanStd(s.mean_rate(), s.std_rate())});
  }
  Table success(
      {"TASK", "POLICY", "OBJECT", "TRIALS", "SUCCESS (mean score)", "FULL SUCCESS [95 % Wilson]"});
  for (const v1::SuccessStat& s : stats.success()) {
    const int full = FullSuccesses(s);
    const stats::Interval interval = stats::WilsonInterval(full, static_cast<int>(s.trials()));
    success.AddRow({s.task(), OrDash(s.policy_version()), OrDash(s.object()),
                    absl::StrCat(s.trials()), Fixed(s.mean_score(), 3),
                    absl::StrCat(full, "/", s.trials(), " [", Fixed(interval.low, 2), ", ",
                                 Fixed(interval.high, 2), "]")});
  }
  return absl::StrCat("Intervention rate per round and method\n", intervention.Render(),
                      "\nSuccess per policy version and object\n", success.Render());
}

json JobJson(const v1::TrainingJob& job) {
  return json{
      {"job_id", job.job_id()},
      {"state", JobStateName(job.state())},
      {"trigger", job.trigger()},
      {"task", job.task()},
      {"base_policy_version", job.base_policy_version()},
      {"demo_episodes", job.dataset().demo_episode_ids_size()},
      {"corrected_episodes", job.dataset().corrected_episode_ids_size()},
      {"model", job.config().model()},
      {"epoch", job.progress().epoch()},
      {"total_epochs", job.progress().total_epochs()},
      {"loss", job.progress().loss()},
      {"eta_s", job.progress().eta_s()},
      {"result_policy_version", job.result_policy_version()},
      {"error", job.error()},
      {"created_ns", job.created_ns()},
      {"started_ns", job.started_ns()},
      {"finished_ns", job.finished_ns()},
      {"deploy_on_success", job.deploy_on_success()},
  };
}

std::string JobsTable(const std::vector<v1::TrainingJob>& jobs) {
  Table table({"JOB", "STATE", "TRIGGER", "TASK", "BASE", "DATA (demo+corr)", "EPOCH", "LOSS",
               "RESULT", "CREATED (UTC)", "ERROR"});
  for (const v1::TrainingJob& job : jobs) {
    table.AddRow({job.job_id(), JobStateName(job.state()), OrDash(job.trigger()),
                  OrDash(job.task()), OrDash(job.base_policy_version()),
                  absl::StrCat(job.dataset().demo_episode_ids_size(), "+",
                               job.dataset().corrected_episode_ids_size()),
                  absl::StrCat(job.progress().epoch(), "/", job.progress().total_epochs()),
                  absl::StrFormat("%.4g", job.progress().loss()),
                  OrDash(job.result_policy_version()), UtcTime(job.created_ns()), job.error()});
  }
  return table.Render();
}

std::string JobLine(const v1::TrainingJob& job) {
  std::string line =
      absl::StrFormat("job %s %s epoch %u/%u loss %.4g", job.job_id(), JobStateName(job.state()),
                      job.progress().epoch(), job.progress().total_epochs(), job.progress().loss());
  if (job.state() == v1::JOB_STATE_RUNNING && job.progress().eta_s() > 0.0) {
    absl::StrAppendFormat(&line, " eta %.0f s", job.progress().eta_s());
  }
  if (!job.result_policy_version().empty()) {
    absl::StrAppend(&line, " -> policy ", job.result_policy_version());
  }
  if (!job.error().empty()) absl::StrAppend(&line, " error: ", job.error());
  return line;
}

json PoliciesJson(const v1::ListPoliciesResponse& policies) {
  json list = json::array();
  for (const v1::PolicyInfo& p : policies.policies()) {
    json metrics = json::object();
    for (const auto& [name, value] : p.metrics()) metrics[name] = value;
    list.push_back(
        json{{"version", p.version()},
             {"parent_version", p.parent_version()},
             {"training_job_id", p.training_job_id()},
             {"sha256_hex", p.sha256_hex()},
             {"size_bytes", p.size_bytes()},
             {"model", p.model()},
             {"task", p.task()},
             {"created_ns", p.created_ns()},
             {"metrics", std::move(metrics)},
             {"arms", json(std::vector<std::string>(p.arms().begin(), p.arms().end()))}});
  }
  json rollout = json::array();
  for (const v1::ArmRollout& r : policies.rollout()) {
    rollout.push_back(json{{"arm_id", r.arm_id()},
                           {"acked_version", r.acked_version()},
                           {"pending_version", r.pending_version()},
                           {"error", r.error()}});
  }
  return json{{"policies", std::move(list)}, {"rollout", std::move(rollout)}};
}

std::string PoliciesText(const v1::ListPoliciesResponse& policies) {
  Table list({"VERSION", "PARENT", "JOB", "MODEL", "TASK", "SIZE kB", "SHA256", "CREATED (UTC)",
              "FINAL LOSS", "ARMS"});
  for (const v1::PolicyInfo& p : policies.policies()) {
    auto loss = p.metrics().find("final_loss");
    list.AddRow({p.version(), OrDash(p.parent_version()), OrDash(p.training_job_id()),
                 OrDash(p.model()), OrDash(p.task()), Fixed(p.size_bytes() / 1024.0, 1),
                 p.sha256_hex().substr(0, 12), UtcTime(p.created_ns()),
                 loss == p.metrics().end() ? "-" : absl::StrFormat("%.4g", loss->second),
                 OrDash(absl::StrJoin(p.arms(), ","))});
  }
  Table rollout({"ARM", "RUNNING", "PENDING", "ERROR"});
  for (const v1::ArmRollout& r : policies.rollout()) {
    rollout.AddRow({r.arm_id(), OrDash(r.acked_version()), OrDash(r.pending_version()), r.error()});
  }
  return absl::StrCat(list.Render(), "\n", rollout.Render());
}

namespace {

// The requested arms the deploy did not reach now, in the order asked.
std::vector<std::string> NotReached(const v1::DeployResponse& response,
                                    const std::vector<std::string>& requested) {
  std::vector<std::string> waiting;
  for (const std::string& arm : requested) {
    if (std::find(response.arm_ids().begin(), response.arm_ids().end(), arm) ==
        response.arm_ids().end()) {
      waiting.push_back(arm);
    }
  }
  return waiting;
}

}  // namespace

json DeployJson(const v1::DeployResponse& response, const std::vector<std::string>& requested) {
  return json{{"arm_ids", json(std::vector<std::string>(response.arm_ids().begin(),
                                                        response.arm_ids().end()))},
              {"waiting_for_reconnect", json(NotReached(response, requested))}};
}

std::string DeployText(const std::string& what, const v1::DeployResponse& response,
                       const std::vector<std::string>& requested) {
  std::string text = absl::StrCat(what, " started on ", response.arm_ids_size(), " arm(s):");
  for (const std::string& arm : response.arm_ids()) absl::StrAppend(&text, " ", arm);
  absl::StrAppend(&text, "\n");
  const std::vector<std::string> waiting = NotReached(response, requested);
  if (!waiting.empty()) {
    absl::StrAppend(&text, "not connected now: ", absl::StrJoin(waiting, " "),
                    " (each gets it when it reconnects)\n");
  }
  absl::StrAppend(&text, "(each arm's acknowledgement shows in `drc-console policies list`)\n");
  return text;
}

}  // namespace drc::console
