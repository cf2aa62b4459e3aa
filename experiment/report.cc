#include "experiment/report.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "common/stats.h"

namespace drc::experiment {

using stats::BinomialTwoSidedP;
using stats::FisherExactTwoSidedP;
using stats::Interval;
using stats::JonckheereTerpstra;
using stats::McNemarExactP;
using stats::PairedCounts;
using stats::TrendTest;
using stats::WilsonInterval;
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string Fixed(double v, int digits = 2) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, v);
  return buffer;
}

double Get(const json& j, const char* key, double fallback = 0.0) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

// Writes `script` as <dir>/<name>.gp and runs gnuplot on it there; false when gnuplot failed or
// is missing (its errors go to <name>.log).
bool RunGnuplot(const fs::path& dir, const std::string& name, const std::string& script) {
  std::ofstream(dir / (name + ".gp")) << script;
  const std::string command =
      "cd '" + dir.string() + "' && gnuplot " + name + ".gp 2> " + name + ".log";
  return std::system(command.c_str()) == 0;
}

// The paper's success rates of `task` ({"pretrained", "round3"} from PaperFigures()); null for a
// task the paper gives none for.
json PaperSuccessOf(const json& paper, const std::string& task) {
  const std::string key = task + "_success";
  return paper.is_object() && paper.contains(key) && paper[key].is_object() ? paper[key] : json();
}

// The paper's success rate at `round` as a table cell: "0.15" at round 0, "~0.90" at round 3,
// empty elsewhere.
std::string PaperSuccessCell(const json& paper_success, int round) {
  if (!paper_success.is_object()) return "";
  if (round == 0 && paper_success.contains("pretrained")) {
    return Fixed(Get(paper_success, "pretrained"));
  }
  if (round == 3 && paper_success.contains("round3")) {
    return "~" + Fixed(Get(paper_success, "round3"));
  }
  return "";
}

// The paper's DRC / absolute intervention ratio: one less its reported reduction (0.30 -> 0.70).
double PaperRatio(const json& paper) {
  return 1.0 - Get(paper, "intervention_reduction_drc_vs_absolute", 0.30);
}

// What the success tables say about their columns.
constexpr char kSuccessColumns[] =
    "\"Full successes\" count the trials that scored 1; the full-success rate is full successes / "
    "trials with its Wilson 95 % interval. The paper's column is its success rate (full "
    "successes / trials): compare it with the full-success rate, not with the mean score (1 / "
    "0.5 / 0 per trial).";

// The colour of each correction method, the same in every plot.
constexpr char kDrcColour[] = "#0072B2";
constexpr char kAbsoluteColour[] = "#E69F00";

// One task's per-round numbers for the plots.
struct TaskPlot {
  struct Rates {
    int round = 0;
    double drc = 0, drc_std = 0, absolute = 0, absolute_std = 0;
    double ratio = -1;  // DRC / absolute as the tables give it; negative when there is none.
  };
  struct Success {
    int round = 0;
    int successes = 0, trials = 0;
  };
  std::string task;
  std::vector<Rates> rates;       // DRC and absolute intervention rate, mean ± std.
  std::vector<Success> success;   // Rounds whose full successes were counted.
  bool has_success_rows = false;  // The task has rounds, counted or not.
};

// The scripts of the per-round plots of a report and of a summary, and their data files written
// into `dir`:
// - <prefix>intervention.png, one panel per task with intervention rows: DRC and absolute bars
//   per round (mean ± std: `rate_spread`), the DRC / absolute ratio above each pair and the
//   paper's ratio drawn over the DRC bar as a dashed line at that fraction of absolute's;
//   <prefix>intervention.dat holds "task round drc std absolute std ratio" (ratio -1: none).
// - <prefix>success.png: per task the full-success rate (full successes / trials) with its
//   Wilson 95 % interval (`success_spread` says over what), the tasks offset sideways, and the
//   paper's round-0 and round-3 rates; <prefix>success.dat holds "task round successes trials
//   rate low high".
// Either script is empty when no task has its data. Every range is fixed so that a panel without
// points does not stop gnuplot.
struct PlotScripts {
  std::string intervention, success;
};

PlotScripts RoundPlots(const fs::path& dir, const std::string& prefix,
                       const std::vector<TaskPlot>& tasks, const json& paper,
                       const std::string& rate_spread, const std::string& success_spread) {
  std::ostringstream intervention_dat, success_dat;
  std::vector<const TaskPlot*> rate_tasks, success_tasks;
  double rate_max = 0.0;
  int last_rate_round = 0, last_success_round = 3;  // The paper's rounds 0..3 at least.
  for (const TaskPlot& t : tasks) {
    for (const TaskPlot::Rates& r : t.rates) {
      intervention_dat << t.task << " " << r.round << " " << r.drc << " " << r.drc_std << " "
                       << r.absolute << " " << r.absolute_std << " " << r.ratio << "\n";
      rate_max = std::max({rate_max, r.drc + r.drc_std, r.absolute + r.absolute_std});
      last_rate_round = std::max(last_rate_round, r.round);
    }
    for (const TaskPlot::Success& s : t.success) {
      const Interval interval = WilsonInterval(s.successes, s.trials);
      success_dat << t.task << " " << s.round << " " << s.successes << " " << s.trials << " "
                  << static_cast<double>(s.successes) / s.trials << " " << interval.low << " "
                  << interval.high << "\n";
      last_success_round = std::max(last_success_round, s.round);
    }
    if (!t.rates.empty()) rate_tasks.push_back(&t);
    if (t.has_success_rows) success_tasks.push_back(&t);
  }
  std::ofstream(dir / (prefix + "intervention.dat")) << intervention_dat.str();
  std::ofstream(dir / (prefix + "success.dat")) << success_dat.str();
  PlotScripts out;
  const std::string ratio = Fixed(PaperRatio(paper));
  if (!rate_tasks.empty()) {
    const std::string dat = "'" + prefix + "intervention.dat'";
    const std::string x_range = "[-0.5:" + std::to_string(last_rate_round) + ".5]";
    const std::string y_max = Fixed(rate_max > 0 ? rate_max * 1.45 : 0.1, 3);
    std::ostringstream gp;
    gp << "set terminal pngcairo size " << std::max(800, 480 * static_cast<int>(rate_tasks.size()))
       << ",560 font \",11\"\nset output '" << prefix << "intervention.png'\n"
       << "set multiplot layout 1," << rate_tasks.size()
       << " title \"Intervention rate per round: DRC against absolute, same policy and scenes\\n"
          "boxes: mean, whiskers: ± std "
       << rate_spread << "; numbers: DRC / absolute\\ndashed: the paper's DRC = " << ratio
       << " × absolute\"\n"
       << "set grid ytics\nset style fill solid 0.85 border -1\n"
          "set xlabel 'policy round (0 = pretrained)'\nset ylabel 'intervention steps / steps'\n"
          "set xrange "
       << x_range << "\nset xtics 0,1," << last_rate_round << " scale 0"
       << "\nset yrange [0:" << y_max << "]\nset key top right\n";
    // The ± std bars: vectors with flat heads (gnuplot's error bars leave a hole at the point).
    static constexpr char kBar[] =
        "with vectors heads size screen 0.006,90 lw 1.2 lc rgb 'black' notitle";
    bool first = true;
    for (const TaskPlot* t : rate_tasks) {
      const std::string is = "strcol(1) eq '" + t->task + "'";
      gp << "set title '" << t->task << "'\n";
      if (!first) gp << "unset key\n";
      first = false;
      gp << "plot " << dat << " using ($2-0.18):(" << is
         << " ? $3 : NaN):(0.34) with boxes lc rgb '" << kDrcColour << "' title 'DRC', \\\n"
         << "     '' using ($2-0.18):(" << is << " && $4 > 0 ? $3-$4 : NaN):(0):(2*$4) " << kBar
         << ", \\\n"
         << "     '' using ($2+0.18):(" << is << " ? $5 : NaN):(0.34) with boxes lc rgb '"
         << kAbsoluteColour << "' title 'absolute', \\\n"
         << "     '' using ($2+0.18):(" << is << " && $6 > 0 ? $5-$6 : NaN):(0):(2*$6) " << kBar
         << ", \\\n"
         << "     '' using ($2-0.35):(" << is << " && $5 > 0 ? " << ratio
         << "*$5 : NaN):(0.34):(0) with vectors nohead dt (6,3) lw 3 lc rgb 'black' title "
         << "'paper: DRC = " << ratio << " × absolute', \\\n"
         << "     '' using 2:(" << is << " && $7 >= 0 ? ($3+$4 > $5+$6 ? $3+$4 : $5+$6) + " << y_max
         << "*0.03 : NaN):(sprintf('%.2f', $7)) with labels font ',10' notitle\n";
    }
    gp << "unset multiplot\n";
    out.intervention = gp.str();
  }
  if (!success_tasks.empty()) {
    // Filled (ours) and hollow (paper) point types per task: circle, square, triangle, diamond.
    static constexpr int kFilled[] = {7, 5, 9, 13}, kHollow[] = {6, 4, 8, 12};
    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,560 font \",11\"\nset output '" << prefix
       << "success.png'\n"
          "set title \"Full-success rate per round: full successes (score 1) / trials, "
       << success_spread
       << "\\nbars: Wilson 95 % interval; hollow grey: the paper's success rate at rounds 0 and "
          "3\"\n"
          "set grid ytics\nset xlabel 'policy round (0 = pretrained)'\n"
          "set ylabel 'full successes / trials'\nset xrange [-0.5:"
       << last_success_round << ".5]\nset xtics 0,1," << last_success_round
       << "\nset yrange [0:1.05]\nset key outside right top\n$paper << EOD\n";
    for (const TaskPlot* t : success_tasks) {
      const json paper_success = PaperSuccessOf(paper, t->task);
      if (!paper_success.is_object()) continue;
      if (paper_success.contains("pretrained")) {
        gp << t->task << " 0 " << Get(paper_success, "pretrained") << "\n";
      }
      if (paper_success.contains("round3")) {
        gp << t->task << " 3 " << Get(paper_success, "round3") << "\n";
      }
    }
    gp << "EOD\nplot ";
    const int n = static_cast<int>(success_tasks.size());
    for (int i = 0; i < n; ++i) {
      const std::string& task = success_tasks[i]->task;
      const std::string is = "strcol(1) eq '" + task + "'";
      char offset[16];
      std::snprintf(offset, sizeof(offset), "%+.2f", (i - (n - 1) / 2.0) * 0.14);
      const std::string dat = "'" + prefix + "success.dat'";
      const std::string x = "($2" + std::string(offset) + ")";
      // The interval bars solid, the line through the rates dashed per task.
      gp << (i == 0 ? "" : ", \\\n     ") << dat << " using " << x << ":(" << is
         << " ? $5 : NaN):6:7 with yerrorbars lc rgb 'black' lw 1.5 pt " << kFilled[i % 4]
         << " ps 1.3 notitle, \\\n     " << dat << " using " << x << ":(" << is
         << " ? $5 : NaN) with linespoints lc rgb 'black' lw 2 dt " << 1 + i << " pt "
         << kFilled[i % 4] << " ps 1.3 title '" << task << "', \\\n     $paper using " << x << ":("
         << is << " ? $3 : NaN) with points lc rgb '#808080' lw 2 pt " << kHollow[i % 4]
         << " ps 2.2 title '" << task << ", paper'";
    }
    gp << "\n";
    out.success = gp.str();
  }
  return out;
}

// Mean, sample standard deviation and the values themselves.
json Stat(const std::vector<double>& values) {
  double mean = 0.0, var = 0.0;
  for (double v : values) mean += v;
  if (!values.empty()) mean /= values.size();
  for (double v : values) var += (v - mean) * (v - mean);
  return {{"mean", mean},
          {"std", values.size() > 1 ? std::sqrt(var / (values.size() - 1)) : 0.0},
          {"n", values.size()},
          {"values", values}};
}

std::string MeanStd(const json& stat, int digits = 2) {
  if (!stat.is_object() || Get(stat, "n") == 0) return "";
  return Fixed(Get(stat, "mean"), digits) + " ± " + Fixed(Get(stat, "std"), digits);
}

// Two significant digits, trailing zeros kept: 0.34, 0.0020, 2.7e-10, 1.0.
std::string FormatP(double p) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%#.2g", p);
  return buffer;
}

std::string FormatInterval(const Interval& interval) {
  return "[" + Fixed(interval.low) + ", " + Fixed(interval.high) + "]";
}

// Full successes (score 1), trials and the score sum of one or more success entries.
struct Tally {
  int successes = 0;
  int trials = 0;
  double score_sum = 0.0;
  bool counted = true;  // False once an entry had neither successes nor full_success_fraction.

  void Add(const json& entry) {
    const int n = static_cast<int>(Get(entry, "trials"));
    int k = 0;
    if (entry.contains("successes") && entry["successes"].is_number()) {
      k = entry["successes"].get<int>();
    } else if (entry.contains("full_success_fraction")) {
      // Files from before "successes": the fraction is successes / trials exactly.
      k = static_cast<int>(std::lround(Get(entry, "full_success_fraction") * n));
    } else {
      counted = false;
    }
    trials += std::max(n, 0);
    // A hand-edited file must not abort the report: keep the counts in range.
    successes += std::clamp(k, 0, std::max(n, 0));
    score_sum += Get(entry, "mean_score") * std::max(n, 0);
  }
  Interval Wilson() const { return WilsonInterval(successes, trials); }
  double MeanScore() const { return trials > 0 ? score_sum / trials : 0.0; }
  // "17/20", or "—" when the entries did not count full successes.
  std::string Fraction() const {
    return counted ? std::to_string(successes) + "/" + std::to_string(trials) : "—";
  }
  std::string WilsonText() const { return counted ? FormatInterval(Wilson()) : "—"; }
  // "0.85 [0.64, 0.95]": the full-success rate and its Wilson interval; "—" without counts.
  std::string RateText() const {
    if (!counted || trials == 0) return "—";
    return Fixed(static_cast<double>(successes) / trials) + " " + FormatInterval(Wilson());
  }
  json ToJson() const {
    json out = {{"trials", trials}, {"mean_score", MeanScore()}};
    if (counted) {
      const Interval interval = Wilson();
      out["successes"] = successes;
      out["interval95"] = {interval.low, interval.high};
    }
    return out;
  }
};

Tally TallyOf(const json& entry) {
  Tally tally;
  tally.Add(entry);
  return tally;
}

bool HasScenes(const json& entry) {
  return entry.is_object() && entry.contains("scores_by_scene") &&
         entry["scores_by_scene"].is_object();
}

// Pairs the scenes scored in both entries' scores_by_scene (A = a, B = b); a scene counts as a
// success when its score is >= 1. All zero when either has no scores_by_scene.
PairedCounts PairScenes(const json& a, const json& b) {
  PairedCounts counts;
  if (!HasScenes(a) || !HasScenes(b)) return counts;
  const json& b_scores = b["scores_by_scene"];
  for (const auto& [scene, a_score] : a["scores_by_scene"].items()) {
    if (!b_scores.contains(scene) || !a_score.is_number() || !b_scores[scene].is_number()) {
      continue;
    }
    const bool a_success = a_score.get<double>() >= 1.0;
    const bool b_success = b_scores[scene].get<double>() >= 1.0;
    counts.both += a_success && b_success;
    counts.only_a += a_success && !b_success;
    counts.only_b += !a_success && b_success;
    counts.neither += !a_success && !b_success;
  }
  return counts;
}

int Scenes(const PairedCounts& c) { return c.both + c.only_a + c.only_b + c.neither; }

void AddTo(PairedCounts& total, const PairedCounts& c) {
  total.both += c.both;
  total.only_a += c.only_a;
  total.only_b += c.only_b;
  total.neither += c.neither;
}

// {"scenes", "both", "only_<a_name>", "only_<b_name>", "neither", "mcnemar_p"}.
json PairedJson(const PairedCounts& c, const std::string& a_name, const std::string& b_name) {
  return {{"scenes", Scenes(c)},        {"both", c.both},       {"only_" + a_name, c.only_a},
          {"only_" + b_name, c.only_b}, {"neither", c.neither}, {"mcnemar_p", McNemarExactP(c)}};
}

// "both 5, only round 0 1, only round 3 9, neither 5; McNemar exact two-sided p = 0.021".
std::string PairedText(const PairedCounts& c, const std::string& a_name,
                       const std::string& b_name) {
  return "both " + std::to_string(c.both) + ", only " + a_name + " " + std::to_string(c.only_a) +
         ", only " + b_name + " " + std::to_string(c.only_b) + ", neither " +
         std::to_string(c.neither) + "; McNemar exact two-sided p = " + FormatP(McNemarExactP(c));
}

// The success entry of `round` in a task's "success" array; null when there is none.
const json* SuccessOfRound(const json& task, int round) {
  if (!task.contains("success")) return nullptr;
  for (const json& row : task["success"]) {
    if (row["round"].get<int>() == round) return &row;
  }
  return nullptr;
}

// The highest round in a task's "success" array; -1 when it has none.
int LastRound(const json& task) {
  int last = -1;
  for (const json& row : task.value("success", json::array())) {
    last = std::max(last, row["round"].get<int>());
  }
  return last;
}

// The per-round success table, then the paired test of the last round against round 0.
std::string SuccessSection(const std::string& task, const json& out, const json& paper) {
  std::ostringstream md;
  md << "### Success per round\n\n"
     << kSuccessColumns
     << "\n\n| round | policy | full successes (score 1) | full-success rate [Wilson 95 %] | "
        "paper's success rate | mean score |\n|---|---|---|---|---|---|\n";
  const json paper_success = PaperSuccessOf(paper, task);
  if (!out.contains("success")) return md.str();
  for (const json& row : out["success"]) {
    const int round = row["round"].get<int>();
    const Tally tally = TallyOf(row);
    md << "| " << round << " | " << row["policy_version"].get<std::string>() << " | "
       << tally.Fraction() << " | " << tally.RateText() << " | "
       << PaperSuccessCell(paper_success, round) << " | " << Fixed(Get(row, "mean_score"))
       << " |\n";
  }
  const int last = LastRound(out);
  const json* first = SuccessOfRound(out, 0);
  const json* last_row = last > 0 ? SuccessOfRound(out, last) : nullptr;
  if (first != nullptr && last_row != nullptr && HasScenes(*first) && HasScenes(*last_row)) {
    const PairedCounts c = PairScenes(*first, *last_row);
    if (Scenes(c) == 0) return md.str();
    const std::string r = "round " + std::to_string(last);
    md << "\nPaired exact test, " << r << " against round 0 on the " << Scenes(c)
       << " scenes both evaluated (success = score 1): " << PairedText(c, "round 0", r) << ".\n";
  }
  return md.str();
}

// The ablation table: each mode's policy, trained from round 0 on round 0's corrections, against
// round 0 on the same evaluation scenes.
std::string AblationSection(const json& out, const json& options) {
  if (!out.contains("ablation") || !out["ablation"].is_array()) return "";
  std::ostringstream md;
  md << "\n### Ablation: which corrections teach\n\nEach policy is the round-0 policy trained "
        "once on round 0's corrections as the mode selects, evaluated on round 0's evaluation "
        "scenes; the last column pairs it with round 0 scene by scene (McNemar exact, "
        "two-sided).";
  // The task's own choice (results.json since 2026-12-16), else the run's option.
  const json& chosen =
      out.contains("corrections") ? out["corrections"] : options.value("corrections", json());
  if (chosen.is_string() && !chosen.get<std::string>().empty()) {
    md << " The main protocol's rounds used `" << chosen.get<std::string>() << "`.";
  }
  md << "\n\n| mode | description | corrected episodes | full successes | 95 % interval | mean "
        "score | vs round 0: only round 0 / only mode, p |\n|---|---|---|---|---|---|---|\n";
  const json* round0 = SuccessOfRound(out, 0);
  for (const json& row : out["ablation"]) {
    const json success = row.value("success", json::object());
    const Tally tally = TallyOf(success);
    std::string paired;
    if (round0 != nullptr && HasScenes(*round0) && HasScenes(success)) {
      const PairedCounts c = PairScenes(*round0, success);
      paired = std::to_string(c.only_a) + " / " + std::to_string(c.only_b) +
               ", p = " + FormatP(McNemarExactP(c));
    }
    md << "| " << row.value("mode", "") << " | " << row.value("description", "") << " | "
       << static_cast<int>(Get(row, "corrected_episodes")) << " | " << tally.Fraction() << " | "
       << tally.WilsonText() << " | " << Fixed(tally.MeanScore()) << " | " << paired << " |\n";
  }
  return md.str();
}

// Corrected episodes against the same policy alone on the same scenes, per intervention row.
std::string UncorrectedSection(const json& out) {
  bool any = false;
  for (const json& row : out.value("intervention", json::array())) {
    any = any || (row.contains("uncorrected") && row["uncorrected"].is_object());
  }
  if (!any) return "";
  std::ostringstream md;
  md << "\nCorrected episodes against the same policy without an operator on the same scenes: "
        "mean scores over the scenes both ran, how many scenes the correction scored better / "
        "the same / worse on, and McNemar's exact p on full successes.\n\n"
        "| round | method | scenes | corrected mean score | uncorrected mean score | corrected "
        "better / same / worse | McNemar p |\n|---|---|---|---|---|---|---|\n";
  for (const json& row : out["intervention"]) {
    if (!row.contains("uncorrected") || !row["uncorrected"].is_object()) continue;
    const json& alone = row["uncorrected"];
    md << "| " << row["round"].get<int>() << " | " << row["method"].get<std::string>() << " | ";
    if (!HasScenes(row) || !HasScenes(alone)) {
      md << " | " << Fixed(Get(row, "mean_score")) << " | " << Fixed(Get(alone, "mean_score"))
         << " | | |\n";
      continue;
    }
    int scenes = 0, better = 0, same = 0, worse = 0;
    double corrected_sum = 0.0, alone_sum = 0.0;
    const json& alone_scores = alone["scores_by_scene"];
    for (const auto& [scene, score] : row["scores_by_scene"].items()) {
      if (!alone_scores.contains(scene) || !score.is_number() || !alone_scores[scene].is_number()) {
        continue;
      }
      const double corrected = score.get<double>(), uncorrected = alone_scores[scene].get<double>();
      ++scenes;
      corrected_sum += corrected;
      alone_sum += uncorrected;
      better += corrected > uncorrected;
      same += corrected == uncorrected;
      worse += corrected < uncorrected;
    }
    const PairedCounts c = PairScenes(row, alone);
    md << scenes << " | " << Fixed(scenes > 0 ? corrected_sum / scenes : 0.0) << " | "
       << Fixed(scenes > 0 ? alone_sum / scenes : 0.0) << " | " << better << " / " << same << " / "
       << worse << " | " << FormatP(McNemarExactP(c)) << " |\n";
  }
  return md.str();
}

// Adds `entry`'s failure counts into `into`.
void AddFailures(const json& entry, json& into) {
  if (!entry.contains("failures") || !entry["failures"].is_object()) return;
  if (!into.is_object()) into = json::object();
  for (const auto& [cause, count] : entry["failures"].items()) {
    if (count.is_number()) into[cause] = into.value(cause, 0) + count.get<int>();
  }
}

// "early_close 3, timeout 1" of a failure-count object.
std::string CausesText(const json& counts) {
  std::string text;
  if (!counts.is_object()) return text;
  for (const auto& [cause, n] : counts.items()) {
    if (n.is_number())
      text += (text.empty() ? "" : ", ") + cause + " " + std::to_string(n.get<int>());
  }
  return text;
}

// DRC against absolute, pooled over runs on the scenes both corrected (a scene is a run's
// seed). `pairs` holds, per comparison key (a round, a sweep cell), each run's DRC row and
// absolute row (Intervention() entries). Per key: intervention steps summed per method, their
// ratio with a 95 % percentile bootstrap interval over scenes (10000 resamples, fixed seed: the
// same files give the same interval), an exact sign test on the per-scene differences, the
// corrected episodes' full successes with Wilson intervals and McNemar's exact test, and the
// failure causes of each method's corrected episodes.
using RowPairs = std::map<std::string, std::vector<std::pair<const json*, const json*>>>;

json ComparePaired(const RowPairs& pairs) {
  struct Pair {
    double drc_steps = 0, absolute_steps = 0;
    bool drc_success = false, absolute_success = false;
  };
  json out = json::object();
  for (const auto& [key, rows] : pairs) {
    std::vector<Pair> list;
    json drc_failures = json::object(), absolute_failures = json::object();
    int runs = 0;
    for (const auto& [drc_row, absolute_row] : rows) {
      const json& drc = *drc_row;
      const json& absolute = *absolute_row;
      if (!drc.contains("intervention_steps_by_scene") ||
          !absolute.contains("intervention_steps_by_scene") || !HasScenes(drc) ||
          !HasScenes(absolute)) {
        continue;
      }
      ++runs;
      AddFailures(drc, drc_failures);
      AddFailures(absolute, absolute_failures);
      const json& absolute_steps = absolute["intervention_steps_by_scene"];
      for (const auto& [scene, steps] : drc["intervention_steps_by_scene"].items()) {
        if (!absolute_steps.contains(scene) || !steps.is_number() ||
            !absolute_steps[scene].is_number()) {
          continue;
        }
        Pair pair;
        pair.drc_steps = steps.get<double>();
        pair.absolute_steps = absolute_steps[scene].get<double>();
        pair.drc_success = Get(drc["scores_by_scene"], scene.c_str()) >= 1.0;
        pair.absolute_success = Get(absolute["scores_by_scene"], scene.c_str()) >= 1.0;
        list.push_back(pair);
      }
    }
    if (list.empty()) continue;
    double drc_sum = 0, absolute_sum = 0;
    int drc_fewer = 0, absolute_fewer = 0, drc_successes = 0, absolute_successes = 0;
    PairedCounts success;
    for (const Pair& pair : list) {
      drc_sum += pair.drc_steps;
      absolute_sum += pair.absolute_steps;
      drc_fewer += pair.drc_steps < pair.absolute_steps;
      absolute_fewer += pair.absolute_steps < pair.drc_steps;
      drc_successes += pair.drc_success;
      absolute_successes += pair.absolute_success;
      success.both += pair.drc_success && pair.absolute_success;
      success.only_a += pair.drc_success && !pair.absolute_success;
      success.only_b += !pair.drc_success && pair.absolute_success;
      success.neither += !pair.drc_success && !pair.absolute_success;
    }
    std::mt19937_64 rng(20261216);
    std::uniform_int_distribution<size_t> pick(0, list.size() - 1);
    std::vector<double> ratios;
    for (int resample = 0; resample < 10000; ++resample) {
      double d = 0, a = 0;
      for (size_t i = 0; i < list.size(); ++i) {
        const Pair& pair = list[pick(rng)];
        d += pair.drc_steps;
        a += pair.absolute_steps;
      }
      if (a > 0) ratios.push_back(d / a);
    }
    std::sort(ratios.begin(), ratios.end());
    const int n = static_cast<int>(list.size());
    const Interval drc_interval = WilsonInterval(drc_successes, n);
    const Interval absolute_interval = WilsonInterval(absolute_successes, n);
    json& r = out[key];
    r = {{"runs", runs},
         {"scenes", n},
         {"drc_intervention_steps", drc_sum},
         {"absolute_intervention_steps", absolute_sum},
         {"scenes_drc_fewer", drc_fewer},
         {"scenes_absolute_fewer", absolute_fewer},
         {"sign_test_p", BinomialTwoSidedP(drc_fewer, drc_fewer + absolute_fewer)},
         {"drc_successes", drc_successes},
         {"drc_interval95", {drc_interval.low, drc_interval.high}},
         {"absolute_successes", absolute_successes},
         {"absolute_interval95", {absolute_interval.low, absolute_interval.high}},
         {"success_paired", PairedJson(success, "drc", "absolute")},
         {"drc_failures", drc_failures},
         {"absolute_failures", absolute_failures}};
    if (absolute_sum > 0) r["ratio"] = drc_sum / absolute_sum;
    if (!ratios.empty()) {
      r["ratio_interval95"] = {ratios[static_cast<size_t>(0.025 * (ratios.size() - 1))],
                               ratios[static_cast<size_t>(0.975 * (ratios.size() - 1))]};
    }
  }
  return out;
}

// j[key] when it is an array, else an empty one; a reference, so pointers into it stay valid
// (json::value returns a copy).
const json& ArrayAt(const json& j, const char* key) {
  static const json* const kEmpty = new json(json::array());
  return j.is_object() && j.contains(key) && j[key].is_array() ? j[key] : *kEmpty;
}

// The rounds' DRC and absolute rows, paired per round (key: the round number).
json PoolMethods(const std::vector<const json*>& task_runs) {
  RowPairs pairs;
  for (const json* t : task_runs) {
    std::map<int, std::map<std::string, const json*>> rows;
    for (const json& row : ArrayAt(*t, "intervention")) {
      rows[row["round"].get<int>()][row.value("method", "")] = &row;
    }
    for (const auto& [round, methods] : rows) {
      if (methods.count("drc") && methods.count("absolute")) {
        pairs[std::to_string(round)].emplace_back(methods.at("drc"), methods.at("absolute"));
      }
    }
  }
  return ComparePaired(pairs);
}

// "x1 h1.4", "x2 adaptive": a sweep cell's key (settle scale, DRC half-life or the adaptive
// rate); sorts as the table reads for scales and half-lives below 10.
std::string SweepKey(double scale, const json& row) {
  char key[64];
  if (row.value("adaptive", false)) {
    std::snprintf(key, sizeof(key), "x%g adaptive (from %.2g s)", scale, Get(row, "half_life_s"));
  } else {
    std::snprintf(key, sizeof(key), "x%g h%.1f s", scale, Get(row, "half_life_s"));
  }
  return key;
}

// The sweep's cells, each run's DRC row paired with its absolute row of the same scale.
json PoolSweep(const std::vector<const json*>& task_runs) {
  RowPairs pairs;
  for (const json* t : task_runs) {
    for (const json& entry : ArrayAt(*t, "sweep")) {
      const double scale = Get(entry, "settle_scale");
      const json* absolute = nullptr;
      for (const json& row : ArrayAt(entry, "rows")) {
        if (row.value("method", "") == "absolute") absolute = &row;
      }
      if (absolute == nullptr) continue;
      for (const json& row : ArrayAt(entry, "rows")) {
        if (row.value("method", "") == "drc")
          pairs[SweepKey(scale, row)].emplace_back(&row, absolute);
      }
    }
  }
  return ComparePaired(pairs);
}

// Per method, every corrected episode's intervention rate by round, pooled over the runs: the
// Jonckheere–Terpstra test of a trend over all the rounds and the Mann–Whitney test of each round
// against the one before (both by relabelling, common/stats.h). The corrected scenes differ from
// round to round, so these are unpaired comparisons. Empty without per-episode rates.
json PoolInterventionTrend(const std::vector<const json*>& task_runs) {
  std::map<std::string, std::map<int, std::vector<double>>> rates;
  for (const json* t : task_runs) {
    for (const json& row : t->value("intervention", json::array())) {
      for (const json& rate : row.value("rates", json::array())) {
        rates[row["method"].get<std::string>()][row["round"].get<int>()].push_back(
            rate.get<double>());
      }
    }
  }
  auto test_json = [](const TrendTest& t) {
    return json{{"j", t.j},
                {"expected_j", t.expected_j},
                {"p", t.p_two_sided},
                {"permutations", t.permutations}};
  };
  json out = json::object();
  for (const auto& [method, by_round] : rates) {
    if (by_round.size() < 2) continue;
    json& m = out[method];
    std::vector<std::vector<double>> groups;
    std::vector<int> rounds;
    for (const auto& [round, values] : by_round) {
      m["rounds"].push_back({{"round", round},
                             {"episodes", values.size()},
                             {"mean", stats::MeanAndSampleStd(values).mean}});
      groups.push_back(values);
      rounds.push_back(round);
    }
    m["trend"] = test_json(JonckheereTerpstra(groups));
    for (size_t k = 1; k < groups.size(); ++k) {
      json adjacent = test_json(JonckheereTerpstra({groups[k - 1], groups[k]}));
      adjacent["from"] = rounds[k - 1];
      adjacent["to"] = rounds[k];
      m["adjacent"].push_back(adjacent);
    }
  }
  return out;
}

}  // namespace

std::string InterventionTrendText(const json& trend) {
  if (trend.empty()) return "";
  std::ostringstream md;
  md << "\nDoes the intervention rate fall from round to round? Every corrected episode's rate "
        "(unpaired: each round corrects new scenes); two-sided tests by 20000 random "
        "relabellings: each round against the one before (Mann–Whitney) and the trend over all "
        "rounds (Jonckheere–Terpstra); falls or rises is by ranks: J below or above its "
        "expectation.\n\n| method | mean "
        "rate by round (episodes) | each round against the one before | trend over the rounds "
        "|\n|---|---|---|---|\n";
  auto direction = [](const json& t) {
    const double j = Get(t, "j"), expected = Get(t, "expected_j");
    return std::string(j < expected ? "falls" : j > expected ? "rises" : "flat");
  };
  for (const auto& [method, m] : trend.items()) {
    std::string rounds, adjacent;
    for (const json& r : m["rounds"]) {
      rounds += (rounds.empty() ? "" : " → ") + Fixed(Get(r, "mean"), 3) + " (" +
                std::to_string(r["episodes"].get<int>()) + ")";
    }
    for (const json& a : m.value("adjacent", json::array())) {
      adjacent += (adjacent.empty() ? "" : "; ") + std::to_string(a["from"].get<int>()) + "→" +
                  std::to_string(a["to"].get<int>()) + " " + direction(a) +
                  ", p = " + FormatP(Get(a, "p"));
    }
    md << "| " << method << " | " << rounds << " | " << adjacent << " | " << direction(m["trend"])
       << ", J = " << Fixed(Get(m["trend"], "j"), 1) << " against "
       << Fixed(Get(m["trend"], "expected_j"), 1) << ", p = " << FormatP(Get(m["trend"], "p"))
       << " |\n";
  }
  return md.str();
}

namespace {

// Counts of one task pooled over runs (`task_runs` are run["tasks"][task]): per round the summed
// full successes and trials; the last round every run reached against round 0, paired over the
// scenes of every run (a scene is (run, seed)) and unpaired (Fisher exact); and per ablation
// mode the summed counts, paired with round 0 of the same run; the intervention-rate trend
// (PoolInterventionTrend).
json PoolTask(const std::vector<const json*>& task_runs) {
  std::map<int, Tally> success;
  std::map<int, int> runs_of_round;
  int last = INT_MAX;
  for (const json* t : task_runs) {
    for (const json& row : t->value("success", json::array())) {
      success[row["round"].get<int>()].Add(row);
      ++runs_of_round[row["round"].get<int>()];
    }
    last = std::min(last, LastRound(*t));
  }
  json pooled = json::object();
  std::map<int, json> round_failures;
  for (const json* t : task_runs) {
    for (const json& row : t->value("success", json::array())) {
      AddFailures(row, round_failures[row["round"].get<int>()]);
    }
  }
  for (const auto& [round, tally] : success) {
    pooled["success"][std::to_string(round)] = tally.ToJson();
    pooled["success"][std::to_string(round)]["runs"] = runs_of_round[round];
    if (!round_failures[round].is_null()) {
      pooled["success"][std::to_string(round)]["failures"] = round_failures[round];
    }
  }
  if (json methods = PoolMethods(task_runs); !methods.empty()) pooled["methods"] = methods;
  if (json trend = PoolInterventionTrend(task_runs); !trend.empty()) {
    pooled["intervention_trend"] = trend;
  }
  if (json sweep = PoolSweep(task_runs); !sweep.empty()) pooled["sweep"] = sweep;
  if (last > 0 && last != INT_MAX && success.count(0) && success.count(last)) {
    json& versus = pooled["last_vs_round0"];
    versus = {
        {"last_round", last}, {"round0", success[0].ToJson()}, {"last", success[last].ToJson()}};
    if (success[0].counted && success[last].counted) {
      versus["fisher_p"] = FisherExactTwoSidedP(success[0].successes, success[0].trials,
                                                success[last].successes, success[last].trials);
    }
    PairedCounts paired;
    int paired_runs = 0;
    for (const json* t : task_runs) {
      const json* first = SuccessOfRound(*t, 0);
      const json* last_row = SuccessOfRound(*t, last);
      if (first == nullptr || last_row == nullptr || !HasScenes(*first) || !HasScenes(*last_row)) {
        continue;
      }
      AddTo(paired, PairScenes(*first, *last_row));
      ++paired_runs;
    }
    if (paired_runs > 0) {
      versus["paired"] = PairedJson(paired, "round0", "last");
      versus["paired"]["runs"] = paired_runs;
    }
  }
  struct Mode {
    Tally tally;
    int runs = 0, corrected_episodes = 0, paired_runs = 0;
    PairedCounts paired;
  };
  std::map<std::string, Mode> modes;
  for (const json* t : task_runs) {
    const json* first = SuccessOfRound(*t, 0);
    for (const json& row : t->value("ablation", json::array())) {
      Mode& mode = modes[row.value("mode", "")];
      const json success = row.value("success", json::object());
      mode.tally.Add(success);
      ++mode.runs;
      mode.corrected_episodes += static_cast<int>(Get(row, "corrected_episodes"));
      if (first != nullptr && HasScenes(*first) && HasScenes(success)) {
        AddTo(mode.paired, PairScenes(*first, success));
        ++mode.paired_runs;
      }
    }
  }
  for (const auto& [name, mode] : modes) {
    json& out = pooled["ablation"][name];
    out = mode.tally.ToJson();
    out["runs"] = mode.runs;
    out["corrected_episodes"] = mode.corrected_episodes;
    if (mode.paired_runs > 0) {
      out["paired_vs_round0"] = PairedJson(mode.paired, "round0", "ablation");
      out["paired_vs_round0"]["runs"] = mode.paired_runs;
    }
  }
  return pooled;
}

// "17/20" and "[0.64, 0.95]" of a pooled {"successes", "trials", "interval95"}; "—" without counts.
std::string PooledFraction(const json& counts) {
  if (!counts.contains("successes")) return "—";
  return std::to_string(counts["successes"].get<int>()) + "/" +
         std::to_string(counts["trials"].get<int>());
}

std::string PooledInterval(const json& counts) {
  if (!counts.contains("interval95")) return "—";
  return FormatInterval(
      {counts["interval95"][0].get<double>(), counts["interval95"][1].get<double>()});
}

// PairedText of a PairedJson.
std::string PairedJsonText(const json& paired, const std::string& a_key, const std::string& b_key,
                           const std::string& a_name, const std::string& b_name) {
  PairedCounts c;
  c.both = paired["both"].get<int>();
  c.only_a = paired["only_" + a_key].get<int>();
  c.only_b = paired["only_" + b_key].get<int>();
  c.neither = paired["neither"].get<int>();
  return PairedText(c, a_name, b_name);
}

// The markdown of ComparePaired's output: one row per key, then the failure causes.
std::string ComparisonTables(const json& compared, const std::string& key_title) {
  std::ostringstream md;
  md << "\n| " << key_title
     << " | scenes | DRC steps | absolute steps | DRC / absolute [95 %] | fewer: DRC / absolute, "
        "p | DRC-corrected full successes [95 %] | absolute-corrected full successes [95 %] | "
        "McNemar p |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  auto interval = [](const json& pair) {
    return FormatInterval({pair[0].get<double>(), pair[1].get<double>()});
  };
  for (const auto& [key, r] : compared.items()) {
    const int n = r["scenes"].get<int>();
    std::string ratio = "—";
    if (r.contains("ratio")) {
      ratio = Fixed(r["ratio"].get<double>());
      if (r.contains("ratio_interval95")) ratio += " " + interval(r["ratio_interval95"]);
    }
    md << "| " << key << " | " << n << " | " << Fixed(Get(r, "drc_intervention_steps"), 0) << " | "
       << Fixed(Get(r, "absolute_intervention_steps"), 0) << " | " << ratio << " | "
       << r["scenes_drc_fewer"].get<int>() << " / " << r["scenes_absolute_fewer"].get<int>()
       << ", p = " << FormatP(Get(r, "sign_test_p")) << " | " << r["drc_successes"].get<int>()
       << "/" << n << " " << interval(r["drc_interval95"]) << " | "
       << r["absolute_successes"].get<int>() << "/" << n << " "
       << interval(r["absolute_interval95"]) << " | "
       << FormatP(Get(r["success_paired"], "mcnemar_p")) << " |\n";
  }
  md << "\nWhy the corrected episodes that did not fully succeed failed:\n\n| " << key_title
     << " | DRC | absolute |\n|---|---|---|\n";
  for (const auto& [key, r] : compared.items()) {
    md << "| " << key << " | " << CausesText(r.value("drc_failures", json())) << " | "
       << CausesText(r.value("absolute_failures", json())) << " |\n";
  }
  return md.str();
}

// The sweep's table (PoolSweep's output).
std::string SweepSection(const json& pooled) {
  if (!pooled.contains("sweep")) return "";
  return "\nWhere DRC wins: DRC against absolute per rail-settle scale (x the paper's ~10 mm "
         "error; each scale with its own demonstrations and pretrained policy) and DRC "
         "half-life (or the adaptive rate), pooled over runs on the same scenes.\n" +
         ComparisonTables(pooled["sweep"], "scale, DRC decay");
}

// The summary.md tables of PoolTask's output.
std::string PooledSection(const json& pooled) {
  if (!pooled.contains("success")) return SweepSection(pooled);
  std::ostringstream md;
  md << "\nPooled over runs: full successes (score 1) summed over the runs, their Wilson 95 % "
        "interval and the trial-weighted mean score.\n\n| round | runs | full successes | 95 % "
        "interval | mean score |\n|---|---|---|---|---|\n";
  std::map<int, const json*> by_round;  // JSON keys sort as text: "10" before "2".
  for (const auto& [round, counts] : pooled["success"].items()) {
    by_round[std::stoi(round)] = &counts;
  }
  for (const auto& [round, counts_pointer] : by_round) {
    const json& counts = *counts_pointer;
    md << "| " << round << " | " << counts["runs"].get<int>() << " | " << PooledFraction(counts)
       << " | " << PooledInterval(counts) << " | " << Fixed(Get(counts, "mean_score")) << " |\n";
  }
  md << "\nWhy the evaluation episodes that did not fully succeed failed (docs/simulation.md, "
        "\"Failure taxonomy\"), pooled over runs.\n\n| round | failures by cause |\n|---|---|\n";
  for (const auto& [round, counts_pointer] : by_round) {
    md << "| " << round << " | " << CausesText(counts_pointer->value("failures", json())) << " |\n";
  }
  if (pooled.contains("methods")) {
    md << "\nDRC against absolute, pooled over runs on the scenes both corrected (same policy, "
          "same scenes): intervention steps summed, their ratio with a 95 % bootstrap interval "
          "over scenes, the scenes where each method needed fewer steps (exact sign test), and "
          "the corrected episodes' full successes (Wilson 95 %; McNemar exact).\n"
       << ComparisonTables(pooled["methods"], "round");
  }
  if (pooled.contains("intervention_trend")) {
    md << InterventionTrendText(pooled["intervention_trend"]);
  }

  if (pooled.contains("last_vs_round0")) {
    const json& versus = pooled["last_vs_round0"];
    const std::string r = "round " + std::to_string(versus["last_round"].get<int>());
    if (versus.contains("paired")) {
      const json& paired = versus["paired"];
      md << "\nPaired exact test, " << r << " against round 0 on " << paired["scenes"].get<int>()
         << " scenes of " << paired["runs"].get<int>() << " runs (a scene is a run's seed): "
         << PairedJsonText(paired, "round0", "last", "round 0", r) << ".\n";
    }
    if (versus.contains("fisher_p")) {
      md << "\nUnpaired check on the pooled counts, " << r << " " << PooledFraction(versus["last"])
         << " against round 0 " << PooledFraction(versus["round0"])
         << ": Fisher exact two-sided p = " << FormatP(versus["fisher_p"].get<double>()) << ".\n";
    }
  }
  if (pooled.contains("ablation")) {
    md << "\nAblation pooled over runs (each mode paired with round 0 of its own run)\n\n| mode | "
          "runs | corrected episodes | full successes | 95 % interval | mean score | vs round 0: "
          "only round 0 / only mode, p |\n|---|---|---|---|---|---|---|\n";
    for (const auto& [mode, counts] : pooled["ablation"].items()) {
      std::string paired;
      if (counts.contains("paired_vs_round0")) {
        const json& c = counts["paired_vs_round0"];
        paired = std::to_string(c["only_round0"].get<int>()) + " / " +
                 std::to_string(c["only_ablation"].get<int>()) +
                 ", p = " + FormatP(c["mcnemar_p"].get<double>());
      }
      md << "| " << mode << " | " << counts["runs"].get<int>() << " | "
         << counts["corrected_episodes"].get<int>() << " | " << PooledFraction(counts) << " | "
         << PooledInterval(counts) << " | " << Fixed(Get(counts, "mean_score")) << " | " << paired
         << " |\n";
    }
  }
  return md.str();
}

// The expert's load in a multi-arm table row, from its summary (drc-console's, one entry per arm
// under "arms" and the expert's own under "expert"): "pedal held s | presses | arms waiting s |
// expert switching s", each summed over the arms; "—" where the summary lacks it.
std::string ExpertLoadCells(const json& summary) {
  const json& arms = summary.is_object() && summary.contains("arms") && summary["arms"].is_object()
                         ? summary["arms"]
                         : json::object();
  auto sum = [&](const char* key, int digits) {
    bool any = false;
    double total = 0.0;
    for (const auto& [arm, entry] : arms.items()) {
      if (entry.is_object() && entry.contains(key) && entry[key].is_number()) {
        any = true;
        total += entry[key].get<double>();
      }
    }
    return any ? Fixed(total, digits) : std::string("—");
  };
  std::string switching = "—";
  if (summary.is_object() && summary.contains("expert") && summary["expert"].is_object() &&
      summary["expert"].contains("switching_sim_s")) {
    switching = Fixed(Get(summary["expert"], "switching_sim_s"), 1);
  }
  return sum("pedal_held_sim_s", 1) + " | " + sum("presses", 0) + " | " + sum("waiting_sim_s", 1) +
         " | " + switching;
}

}  // namespace

json PaperFigures() {
  return {
      {"source",
       "Pan, Cheng & Hughes, Online Imitation Learning for Manipulation via Decaying "
       "Relative Correction through Teleoperation (text of the paper)"},
      {"intervention_reduction_drc_vs_absolute", 0.30},
      {"harvest_success", {{"pretrained", 0.15}, {"round3", 0.9}}},
      {"wipe_success", {{"pretrained", 0.3}, {"round3", 0.8}}},
      {"transfer_round3_policy",
       {{"raspberry", 0.9}, {"orange_tomato", 0.7}, {"green_tomato", 0.1}}},
      {"transfer_adapted_green_tomato", 0.8},
  };
}

void WriteJson(const json& value, const std::string& path) {
  std::ofstream out(path);
  out << value.dump(2) << "\n";
}

absl::Status WriteReport(const json& results, const std::string& out_dir) {
  std::ostringstream md;
  const json& paper = results["paper"];
  md << "# drc experiment report\n\n";
  md << "The paper's protocol run end to end through drc-server, drc-policy, "
     << results["options"]["arms"].get<int>() << " drc-arm (simulated) per task and drc-console's "
     << "simulated expert, all on 127.0.0.1. Every number below was read back from the server's "
        "database; intervention rates are also recomputed from the stored steps.\n\n";
  md << "Protocol as run: `" << results["options"].dump() << "`\n\n";
  md << "Duration: " << Fixed(Get(results, "duration_s"), 0) << " s.\n\n";

  std::ostringstream transfer_dat;
  std::vector<TaskPlot> plot_data;
  for (const auto& [task, out] : results["tasks"].items()) {
    md << "## " << task << "\n\n";
    if (out.contains("sweep") && !out.contains("success")) {
      md << SweepSection(PoolTask({&out}));  // a --sweep run has no rounds
      continue;
    }
    if (out.contains("demonstrations")) {
      md << "Demonstrations (teleop by the simulated expert): "
         << out["demonstrations"]["trials"].get<int>() << " episodes, mean score "
         << Fixed(Get(out["demonstrations"], "mean_score")) << ".\n\n";
    }
    md << SuccessSection(task, out, paper);
    TaskPlot& plot = plot_data.emplace_back();
    plot.task = task;
    if (out.contains("success")) {
      for (const json& row : out["success"]) {
        plot.has_success_rows = true;
        const Tally tally = TallyOf(row);
        if (tally.counted && tally.trials > 0) {
          plot.success.push_back({row["round"].get<int>(), tally.successes, tally.trials});
        }
      }
    }
    md << "\n### Intervention rate, DRC against absolute (same policy each round)\n\n";
    md << "| round | method | episodes | rate mean ± std (from steps) | server stats | DRC / "
          "absolute |\n"
          "|---|---|---|---|---|---|\n";
    std::map<int, std::map<std::string, double>> by_round;
    std::map<int, std::map<std::string, double>> std_by_round;
    if (out.contains("intervention")) {
      for (const json& row : out["intervention"]) {
        by_round[row["round"].get<int>()][row["method"].get<std::string>()] =
            Get(row, "from_steps_mean");
        std_by_round[row["round"].get<int>()][row["method"].get<std::string>()] =
            Get(row, "from_steps_std");
      }
      for (const json& row : out["intervention"]) {
        const int round = row["round"].get<int>();
        const std::string method = row["method"].get<std::string>();
        std::string ratio = "";
        if (method == "absolute" && by_round[round].count("drc") &&
            by_round[round]["absolute"] > 0) {
          ratio = Fixed(by_round[round]["drc"] / by_round[round]["absolute"]) + " (paper ~" +
                  Fixed(PaperRatio(paper)) + ")";
        }
        md << "| " << round << " | " << method << " | " << row["episodes"].get<int>() << " | "
           << Fixed(Get(row, "from_steps_mean"), 3) << " ± " << Fixed(Get(row, "from_steps_std"), 3)
           << " | " << Fixed(Get(row, "server_mean", -1), 3) << " | " << ratio << " |\n";
      }
      md << InterventionTrendText(PoolInterventionTrend({&out}));
      md << "\nWhy: where the expert held the pedal (simulated seconds per task phase, all "
            "episodes), the share of held steps whose offset was at the arm's cap, the presses "
            "(runs of held steps: how many, their median and 90th-percentile length in steps, "
            "the share of held steps in presses over 3 s) and how the corrected episodes "
            "scored.\n\n| round | method | pedal held by phase (s) | held at offset cap | "
            "presses, median / p90 steps | held in presses > 3 s | corrected episodes' mean "
            "score |\n|---|---|---|---|---|---|---|\n";
      for (const json& row : out["intervention"]) {
        std::string phases;
        if (row.contains("pedal_held_sim_s_by_phase")) {
          for (const auto& [phase, seconds] : row["pedal_held_sim_s_by_phase"].items()) {
            phases += (phases.empty() ? "" : ", ") +
                      (phase.empty() ? std::string("no episode") : phase) + " " +
                      Fixed(seconds.get<double>(), 1);
          }
        }
        md << "| " << row["round"].get<int>() << " | " << row["method"].get<std::string>() << " | "
           << phases << " | " << Fixed(Get(row, "held_at_offset_cap_fraction")) << " | "
           << static_cast<int>(Get(row, "presses")) << ", "
           << static_cast<int>(Get(row, "press_steps_median")) << " / "
           << static_cast<int>(Get(row, "press_steps_p90")) << " | "
           << Fixed(Get(row, "held_in_presses_over_3s_fraction")) << " | "
           << Fixed(Get(row, "mean_score")) << " |\n";
      }
      md << UncorrectedSection(out);
      for (const auto& [round, methods] : by_round) {
        TaskPlot::Rates& rates = plot.rates.emplace_back();
        rates.round = round;
        rates.drc = methods.count("drc") ? methods.at("drc") : 0.0;
        rates.drc_std = std_by_round[round]["drc"];
        rates.absolute = methods.count("absolute") ? methods.at("absolute") : 0.0;
        rates.absolute_std = std_by_round[round]["absolute"];
        if (methods.count("drc") && rates.absolute > 0) rates.ratio = rates.drc / rates.absolute;
      }
    }
    md << AblationSection(out, results["options"]);
    if (out.contains("transfer")) {
      md << "\n### Transfer to unseen fruits\n\nEach cell: full successes (score 1) / trials "
            "and, in brackets, the mean score (1 / 0.5 / 0 per trial). The paper's row is its "
            "success rate: compare it with the full successes.\n\n| policy | raspberry | orange "
            "tomato | green tomato |\n|---|---|---|---|\n";
      int index = 0;
      for (const auto& [name, per_object] : out["transfer"].items()) {
        md << "| " << name;
        transfer_dat << "\"" << name << "\"";
        for (const char* object : {"raspberry", "orange_tomato", "green_tomato"}) {
          const double v =
              per_object.contains(object) ? Get(per_object[object], "mean_score") : 0.0;
          Tally tally;
          if (per_object.contains(object)) {
            tally.Add(per_object[object]);
          } else {
            tally.counted = false;
          }
          md << " | " << tally.Fraction() << " (" << Fixed(v) << ")";
          transfer_dat << " " << v;
        }
        md << " |\n";
        transfer_dat << "\n";
        ++index;
      }
      const json& t = paper["transfer_round3_policy"];
      md << "| paper, round-3 policy | ~" << Fixed(t["raspberry"].get<double>()) << " | ~"
         << Fixed(t["orange_tomato"].get<double>()) << " | <"
         << Fixed(t["green_tomato"].get<double>()) << " |\n";
    }
    if (out.contains("multi_arm")) {
      md << "\n### One expert, " << results["options"]["arms"].get<int>()
         << " arms\n\nThe same scenes for both methods. Full successes count the episodes that "
            "scored 1; the expert's load (simulated seconds) is summed over the arms: pedal held, "
            "presses, the time arms needing help waited for it, and its own time switching "
            "between arms. The expert's whole summary is in results.json (tasks."
         << task << ".multi_arm.METHOD.expert).\n\n"
         << "| method | episodes | full successes (score 1) | mean score | intervention rate | "
            "pedal held s | presses | arms waiting s | expert switching s |\n"
            "|---|---|---|---|---|---|---|---|---|\n";
      for (const auto& [method, row] : out["multi_arm"].items()) {
        const json success = row.value("success", json::object());
        const Tally tally = TallyOf(success);
        md << "| " << method << " | " << tally.trials << " | " << tally.Fraction() << " | "
           << Fixed(Get(success, "mean_score")) << " | "
           << Fixed(Get(row.value("intervention", json::object()), "from_steps_mean"), 3) << " | "
           << ExpertLoadCells(row.value("expert", json::object())) << " |\n";
      }
    }
    if (out.contains("policies")) {
      md << "\n### Policies\n\n| round | version | parent | epochs | demos | corrections | final "
            "loss | train s |\n|---|---|---|---|---|---|---|---|\n";
      for (const json& p : out["policies"]) {
        md << "| " << p["round"].get<int>() << " | " << p["version"].get<std::string>() << " | "
           << p["parent"].get<std::string>() << " | " << p["epochs"].get<int>() << " | "
           << p["demo_episodes"].get<int>() << " | " << p["corrected_episodes"].get<int>() << " | "
           << Fixed(Get(p, "final_loss"), 4) << " | " << Fixed(Get(p, "train_seconds"), 1)
           << " |\n";
      }
    }
    md << "\n";
  }

  const fs::path dir(out_dir);
  std::ofstream(dir / "transfer.dat") << transfer_dat.str();
  const PlotScripts round_plots =
      RoundPlots(dir, "", plot_data, paper, "over the corrected episodes", "one run");
  std::string plots = round_plots.intervention + round_plots.success;
  if (!transfer_dat.str().empty()) {
    plots += R"(set terminal pngcairo size 900,500 font ",11"
set output 'transfer.png'
set grid ytics
set key inside top right
set termoption noenhanced
set autoscale x
set xtics autofreq
unset xlabel
set yrange [0:1.05]
set title 'Transfer to unseen fruits (harvest)'
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.6 border -1
set ylabel 'mean score'
plot 'transfer.dat' using 2:xtic(1) title 'raspberry', '' using 3 title 'orange tomato', '' using 4 title 'green tomato'
)";
  }
  const bool plotted = RunGnuplot(dir, "plots", plots);
  md << "## Plots\n\n";
  if (plotted) {
    if (!round_plots.intervention.empty()) md << "![intervention](intervention.png)\n\n";
    if (!round_plots.success.empty()) md << "![success](success.png)\n\n";
    if (!transfer_dat.str().empty()) md << "![transfer](transfer.png)\n";
  } else {
    md << "gnuplot failed or is missing (see plots.log); the data are in the .dat files.\n";
  }
  std::ofstream(dir / "report.md") << md.str();
  return absl::OkStatus();
}

json SummarizeRuns(const std::vector<json>& runs) {
  // task -> key -> values over runs.
  std::map<std::string, std::map<std::string, std::vector<double>>> values;
  std::map<std::string, std::vector<const json*>> task_runs;
  json out;
  for (const json& run : runs) {
    out["runs"].push_back({{"seed", run["options"].value("seed", 0)},
                           {"model", run["options"].value("model", "")},
                           {"tasks", run["options"].value("tasks", json::array())},
                           {"duration_s", Get(run, "duration_s")}});
    if (!run.contains("tasks")) continue;
    for (const auto& [task, t] : run["tasks"].items()) {
      task_runs[task].push_back(&t);
      auto& v = values[task];
      for (const json& row : t.value("success", json::array())) {
        v["success/" + std::to_string(row["round"].get<int>())].push_back(Get(row, "mean_score"));
      }
      std::map<int, std::map<std::string, double>> rate;
      for (const json& row : t.value("intervention", json::array())) {
        const std::string key =
            std::to_string(row["round"].get<int>()) + "/" + row["method"].get<std::string>();
        rate[row["round"].get<int>()][row["method"].get<std::string>()] =
            Get(row, "from_steps_mean");
        v["rate/" + key].push_back(Get(row, "from_steps_mean"));
        v["corrected_score/" + key].push_back(Get(row, "mean_score"));
        v["held_at_cap/" + key].push_back(Get(row, "held_at_offset_cap_fraction"));
      }
      for (const auto& [round, methods] : rate) {
        if (methods.count("drc") && methods.count("absolute") && methods.at("absolute") > 0) {
          v["ratio/" + std::to_string(round)].push_back(methods.at("drc") / methods.at("absolute"));
        }
      }
      if (t.contains("transfer")) {
        for (const auto& [policy, per_object] : t["transfer"].items()) {
          for (const auto& [object, row] : per_object.items()) {
            v["transfer/" + policy + "/" + object].push_back(Get(row, "mean_score"));
          }
        }
      }
      if (t.contains("multi_arm")) {
        for (const auto& [method, row] : t["multi_arm"].items()) {
          v["multi_success/" + method].push_back(Get(row["success"], "mean_score"));
          v["multi_rate/" + method].push_back(Get(row["intervention"], "from_steps_mean"));
        }
      }
    }
  }
  for (const auto& [task, keyed] : values) {
    for (const auto& [key, vs] : keyed) out["tasks"][task][key] = Stat(vs);
    out["tasks"][task]["pooled"] = PoolTask(task_runs[task]);
  }
  return out;
}

absl::Status WriteSummary(const std::vector<std::string>& run_dirs, const std::string& out_dir) {
  std::vector<json> runs;
  for (const std::string& dir : run_dirs) {
    const fs::path path = fs::path(dir) / "results.json";
    std::ifstream in(path);
    if (!in) return absl::NotFoundError("no " + path.string());
    json run = json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (run.is_discarded() || !run.contains("options") || !run.contains("paper")) {
      return absl::InvalidArgumentError(path.string() + " is not a drc-experiment results.json");
    }
    try {
      SummarizeRuns({run});
    } catch (const json::exception& e) {
      return absl::InvalidArgumentError(path.string() + " has a malformed entry: " + e.what());
    }
    runs.push_back(std::move(run));
  }
  if (runs.empty()) return absl::InvalidArgumentError("--summarize needs at least one run folder");
  const json summary = SummarizeRuns(runs);
  const fs::path dir(out_dir);
  fs::create_directories(dir);
  WriteJson(summary, (dir / "summary.json").string());

  const json& paper = runs.front()["paper"];
  std::ostringstream md;
  std::vector<TaskPlot> plot_data;
  md << "# drc experiment: spread over " << runs.size()
     << " runs\n\n| seed | tasks | model | duration s |\n|---|---|---|---|\n";
  for (const json& r : summary["runs"]) {
    std::string tasks;
    for (const json& task : r["tasks"]) {
      tasks += (tasks.empty() ? "" : ", ") + task.get<std::string>();
    }
    md << "| " << r["seed"] << " | " << tasks << " | " << r["model"].get<std::string>() << " | "
       << Fixed(Get(r, "duration_s"), 0) << " |\n";
  }
  md << "\nA cell with ± is the mean ± sample standard deviation over the runs; full successes "
        "are summed over the runs. "
     << kSuccessColumns << "\n";
  for (const auto& [task, t] : summary["tasks"].items()) {
    auto stat = [&](const std::string& key) { return t.contains(key) ? t[key] : json(); };
    const json paper_success = PaperSuccessOf(paper, task);
    const json pooled_success =
        t.contains("pooled") && t["pooled"].contains("success") ? t["pooled"]["success"] : json();
    TaskPlot& plot = plot_data.emplace_back();
    plot.task = task;
    md << "\n## " << task
       << "\n\n| round | full successes (score 1), pooled | full-success rate [Wilson 95 %] | "
          "paper's success rate | mean score | DRC intervention rate | absolute intervention "
          "rate | DRC / absolute (paper ~"
       << Fixed(PaperRatio(paper))
       << ") | DRC-corrected mean score | absolute-corrected mean score | DRC held at offset cap "
          "|\n|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (int round = 0; round < 16; ++round) {
      const std::string r = std::to_string(round);
      const json success = stat("success/" + r), drc = stat("rate/" + r + "/drc");
      if (success.is_null() && drc.is_null()) break;
      const json counts = pooled_success.is_object() && pooled_success.contains(r)
                              ? pooled_success[r]
                              : json::object();
      std::string rate = "—";
      if (counts.contains("successes") && counts["trials"].get<int>() > 0) {
        const int successes = counts["successes"].get<int>(), trials = counts["trials"].get<int>();
        rate = Fixed(static_cast<double>(successes) / trials) + " " + PooledInterval(counts);
        plot.success.push_back({round, successes, trials});
      }
      if (!success.is_null()) plot.has_success_rows = true;
      md << "| " << round << " | " << (success.is_null() ? "" : PooledFraction(counts)) << " | "
         << (success.is_null() ? "" : rate) << " | " << PaperSuccessCell(paper_success, round)
         << " | " << MeanStd(success) << " | " << MeanStd(drc, 3) << " | "
         << MeanStd(stat("rate/" + r + "/absolute"), 3) << " | " << MeanStd(stat("ratio/" + r))
         << " | " << MeanStd(stat("corrected_score/" + r + "/drc")) << " | "
         << MeanStd(stat("corrected_score/" + r + "/absolute")) << " | "
         << MeanStd(stat("held_at_cap/" + r + "/drc")) << " |\n";
      if (!drc.is_null()) {
        const json absolute = stat("rate/" + r + "/absolute");
        const json ratio = stat("ratio/" + r);
        plot.rates.push_back({round, Get(drc, "mean"), Get(drc, "std"), Get(absolute, "mean"),
                              Get(absolute, "std"), ratio.is_null() ? -1.0 : Get(ratio, "mean")});
      }
    }
    std::string transfer_rows;
    for (const auto& [key, value] : t.items()) {
      if (key.rfind("transfer/", 0) == 0) {
        transfer_rows += "| " + key.substr(9) + " | " + MeanStd(value) + " |\n";
      }
    }
    if (!transfer_rows.empty()) {
      md << "\nTransfer (policy/object: mean score)\n\n| policy / object | score |\n|---|---|\n"
         << transfer_rows;
    }
    if (t.contains("pooled")) md << PooledSection(t["pooled"]);
    if (t.contains("multi_success/drc")) {
      md << "\nOne expert, several arms (the expert's load per run is in each run's "
            "report.md)\n\n| method | mean score | intervention rate |\n|---|---|---|\n";
      for (const char* method : {"drc", "absolute"}) {
        md << "| " << method << " | " << MeanStd(stat(std::string("multi_success/") + method))
           << " | " << MeanStd(stat(std::string("multi_rate/") + method), 3) << " |\n";
      }
    }
  }
  std::set<uint64_t> seeds;
  for (const json& r : summary["runs"]) seeds.insert(r["seed"].get<uint64_t>());
  const std::string n = std::to_string(seeds.size());
  const PlotScripts plots = RoundPlots(dir, "summary_", plot_data, paper, "over " + n + " seeds",
                                       "pooled over " + n + " seeds");
  // A --sweep summary has no rounds: only the sweep's plot below.
  if (!plots.intervention.empty() || !plots.success.empty()) {
    md << "\n## Plots\n\n";
    if (RunGnuplot(dir, "summary_plots", plots.intervention + plots.success)) {
      if (!plots.intervention.empty()) md << "![intervention](summary_intervention.png)\n\n";
      if (!plots.success.empty()) md << "![success](summary_success.png)\n";
    } else {
      md << "gnuplot failed or is missing (see summary_plots.log); the data are in the .dat "
            "files.\n";
    }
  }
  // The sweep: DRC / absolute against the half-life, one line per task and settle scale.
  std::ostringstream sweep_dat;
  std::string sweep_plot;
  int sweep_index = 0;
  for (const auto& [task, t] : summary["tasks"].items()) {
    if (!t.contains("pooled") || !t["pooled"].contains("sweep")) continue;
    std::map<double, std::map<double, const json*>> by_scale;
    for (const auto& [key, r] : t["pooled"]["sweep"].items()) {
      double scale = 0, half_life = 0;
      if (std::sscanf(key.c_str(), "x%lf h%lf", &scale, &half_life) == 2) {
        by_scale[scale][half_life] = &r;
      }
    }
    for (const auto& [scale, cells] : by_scale) {
      sweep_dat << "# " << task << " x" << scale << "\n";
      for (const auto& [half_life, r] : cells) {
        if (!r->contains("ratio_interval95")) continue;
        sweep_dat << half_life << " " << Get(*r, "ratio") << " "
                  << (*r)["ratio_interval95"][0].get<double>() << " "
                  << (*r)["ratio_interval95"][1].get<double>() << "\n";
      }
      sweep_dat << "\n\n";
      char title[64];
      std::snprintf(title, sizeof(title), "%s, settle x%g", task.c_str(), scale);
      sweep_plot += std::string(sweep_plot.empty() ? "plot " : ", ") +
                    "'summary_sweep.dat' index " + std::to_string(sweep_index++) +
                    " using 1:2:3:4 with yerrorlines title '" + title + "'";
    }
  }
  if (sweep_index > 0) {
    std::ofstream(dir / "summary_sweep.dat") << sweep_dat.str();
    const std::string sweep_script =
        "set terminal png size 900,600\nset output 'summary_sweep.png'\n"
        "set title 'DRC / absolute intervention steps (95 % bootstrap interval), paired scenes'\n"
        "set xlabel 'DRC half-life (s)'\nset ylabel 'DRC / absolute'\nset logscale x\n"
        "set key outside\nset arrow from graph 0, first 0.7 to graph 1, first 0.7 nohead dt 2\n"
        "set arrow from graph 0, first 1 to graph 1, first 1 nohead\n" +
        sweep_plot + "\n";
    if (RunGnuplot(dir, "summary_sweep", sweep_script)) {
      md << "\n![sweep](summary_sweep.png)\n\n(dashed: the paper's 0.7; solid: parity)\n";
    }
  }
  std::ofstream(dir / "summary.md") << md.str();
  return absl::OkStatus();
}

}  // namespace drc::experiment
