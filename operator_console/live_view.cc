#include "operator_console/live_view.h"

#include <curses.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/log.h"
#include "operator_console/format.h"
#include "operator_console/names.h"
#include "spdlog/sinks/ringbuffer_sink.h"

namespace drc::console {
namespace {

double OffsetMm(const v1::Offset6& o) {
  return 1000.0 * std::sqrt(o.dx_m() * o.dx_m() + o.dy_m() * o.dy_m() + o.dz_m() * o.dz_m());
}

std::string OrDash(const std::string& text) { return text.empty() ? "-" : text; }

std::string Phase(const v1::ArmState& arm) {
  if (!arm.telemetry().has_ground_truth()) return "-";
  const v1::SimGroundTruth& truth = arm.telemetry().ground_truth();
  return absl::StrFormat("%s %.0f%%", OrDash(truth.phase()), truth.progress() * 100.0);
}

// The running episode's intervention rate as the arm counts it: "12% (34)" (34 steps with the
// pedal held), "-" between episodes.
std::string InterventionText(const v1::Telemetry& t) {
  if (t.episode_id().empty() || t.episode_steps() == 0) return "-";
  return absl::StrFormat("%.0f%% (%u)", 100.0 * EpisodeInterventionRate(t),
                         t.episode_intervention_steps());
}

int64_t SteadyMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

std::vector<std::string> ArmColumns() {
  // INTV: the running episode's intervention rate; DECAY: the DRC decay factor s (1 at release,
  // fading to 0); LAST SCORE: the previous episode's.
  return {"#",     "ARM",       "TASK",  "MODE",  "POLICY", "EPISODE", "STEP",       "INTV",
          "PHASE", "OFFSET mm", "DECAY", "PEDAL", "RTT ms", "ATTN",    "LAST SCORE", "WHY"};
}

std::vector<std::string> ArmRowCells(const v1::ArmState& arm) {
  const v1::Telemetry& t = arm.telemetry();
  return {"", arm.arm_id(), OrDash(arm.task()), arm.connected() ? ModeName(t.mode()) : "offline",
          OrDash(arm.policy_version()), OrDash(t.episode_id()),
          t.episode_id().empty() ? "-" : absl::StrCat(t.episode_step()), InterventionText(t),
          Phase(arm),
          // The offset against the arm's cap (how much authority is left), and CAP when the
          // arm clamped the offset at that limit on its last step.
          absl::StrCat(
              absl::StrFormat("%.1f", OffsetMm(t.offset())),
              t.offset_limit_m() > 0.0 ? absl::StrFormat("/%.0f", t.offset_limit_m() * 1000.0) : "",
              t.last_safety().offset_translation_clamped() ? " CAP" : ""),
          absl::StrFormat("%.2f", t.decay_factor()), t.pedal_held() ? "held" : "",
          absl::StrFormat("%.1f", arm.round_trip_s() * 1000.0),
          absl::StrFormat("%.2f", arm.needs_attention()), ScoreText(t.last_score()),
          absl::StrJoin(arm.attention_reasons(), "; ")};
}

std::string PlainArmLine(const v1::ArmState& arm, bool selected) {
  const std::vector<std::string> cells = ArmRowCells(arm);
  const std::vector<std::string> columns = ArmColumns();
  std::string line = selected ? "> " : "  ";
  for (size_t i = 1; i < cells.size(); ++i) {
    if (i > 1) line += " | ";
    absl::StrAppend(&line, columns[i], " ", cells[i]);
  }
  return line;
}

std::string DecayHalfLifeText(double decay_rate, double period_s) {
  if (!(decay_rate > 0.0)) return "never fades";
  const double steps = std::log(0.5) / std::log1p(-std::min(decay_rate, 0.999999));
  const double rounded = std::round(steps);
  return absl::StrFormat("halves in %.0f step%s (%.1f s)", rounded, rounded == 1.0 ? "" : "s",
                         steps * period_s);
}

namespace {

// "drc r=0.050 (halves in 14 steps (1.4 s)) scale 1.00", or "parameters -" before an arm is known.
std::string ParametersText(const SessionStatus& s) {
  if (!s.parameters_known) return "parameters -";
  return absl::StrFormat("%s r=%.3f (%s) scale %.2f", MethodName(s.method), s.decay_rate,
                         DecayHalfLifeText(s.decay_rate, s.period_s), s.motion_scale);
}

}  // namespace

std::string PlainStatusLine(const SessionStatus& s) {
  std::string line = s.link_up ? "link up" : absl::StrCat("LINK DOWN (", s.link_message, ")");
  absl::StrAppend(&line, " | arm ", OrDash(s.selected_arm));
  if (s.handle.pedal) {
    absl::StrAppendFormat(&line, " | pedal DOWN %.1f mm",
                          1000.0 * s.handle.displacement.translation_m.norm());
    if (s.handle.method != v1::CORRECTION_METHOD_UNSPECIFIED) {
      absl::StrAppend(&line, " as ", MethodName(s.handle.method));
    }
    if (s.handle.indexing) absl::StrAppend(&line, ", re-gripping (the arm holds the correction)");
  } else {
    absl::StrAppend(&line, " | pedal up");
  }
  absl::StrAppend(&line, " | ", ParametersText(s));
  absl::StrAppend(&line, " | ", s.input);
  if (!s.activity.empty()) absl::StrAppend(&line, " | ", s.activity);
  if (!s.notice.empty()) absl::StrAppend(&line, " | ", s.notice);
  return line;
}

namespace {

class CursesScreen final : public Screen {
 public:
  CursesScreen() {
    // Log lines written to the terminal would run over the screen and stay there: while it is
    // up they go to rows of its own (the last kKeptLogLines are printed after it closes). Logs
    // redirected to a file stay in the file.
    if (::isatty(STDERR_FILENO)) {
      log_lines_ = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(kKeptLogLines);
      log_route_ = std::make_unique<common::ScopedLogSink>(log_lines_);
    }
    initscr();
    cbreak();
    noecho();
    nodelay(stdscr, TRUE);
    keypad(stdscr, TRUE);
    curs_set(0);
    if (has_colors()) {
      start_color();
      use_default_colors();
      init_pair(1, COLOR_BLACK, COLOR_CYAN);
      init_pair(2, COLOR_RED, -1);
      init_pair(3, COLOR_YELLOW, -1);
    }
  }
  ~CursesScreen() override {
    endwin();
    log_route_.reset();
    if (log_lines_) {
      for (const std::string& line : log_lines_->last_formatted()) std::cerr << line;
    }
  }

  void Draw(const v1::ArmsView& view, const SessionStatus& s) override {
    erase();
    int row = 0;
    mvprintw(row++, 0, "drc-console  server %s  %s", s.server.c_str(),
             s.link_up ? "link up" : ("LINK DOWN: " + s.link_message).c_str());
    mvprintw(row++, 0, "input: %s", s.input.c_str());
    // The arm corrects only inside an episode; between episodes it ignores the pedal.
    bool episode_running = false;
    for (const v1::ArmState& arm : view.arms()) {
      if (arm.arm_id() == s.selected_arm) episode_running = !arm.telemetry().episode_id().empty();
    }
    if (s.handle.pedal) attron(A_BOLD | COLOR_PAIR(2));
    mvprintw(row++, 0, "PEDAL %s  handle %.1f mm  %s",
             !s.handle.pedal     ? "up"
             : !episode_running  ? "DOWN (no episode running: S starts one)"
             : s.handle.indexing ? "DOWN (re-gripping: the arm holds the correction)"
                                 : "DOWN (correcting)",
             1000.0 * s.handle.displacement.translation_m.norm(),
             s.handle.has_gripper
                 ? absl::StrFormat("gripper %.2f", s.handle.gripper_opening).c_str()
                 : "");
    if (s.handle.pedal) attroff(A_BOLD | COLOR_PAIR(2));
    if (s.parameters_known) {
      mvprintw(row++, 0,
               "arm %s   method %s [m]   decay rate %.3f, %s [ / ]   motion scale %.2f [- / =]",
               s.selected_arm.c_str(), MethodName(s.method).c_str(), s.decay_rate,
               DecayHalfLifeText(s.decay_rate, s.period_s).c_str(), s.motion_scale);
    } else {
      mvprintw(row++, 0, "arm %s   (parameters not known yet)",
               s.selected_arm.empty() ? "-" : s.selected_arm.c_str());
    }
    ++row;

    Table table(ArmColumns());
    int index = 1;
    for (const v1::ArmState& arm : view.arms()) {
      std::vector<std::string> cells = ArmRowCells(arm);
      cells[0] = absl::StrCat(index++);
      table.AddRow(std::move(cells));
    }
    const std::string rendered = table.Render();
    size_t start = 0;
    int line_index = 0;
    while (start < rendered.size()) {
      const size_t end = rendered.find('\n', start);
      const std::string line = rendered.substr(start, end - start);
      const bool selected = line_index > 0 && line_index - 1 < view.arms_size() &&
                            view.arms(line_index - 1).arm_id() == s.selected_arm;
      const bool alert = line_index > 0 && line_index - 1 < view.arms_size() &&
                         view.arms(line_index - 1).needs_attention() >= 0.8;
      if (selected) attron(COLOR_PAIR(1) | A_BOLD);
      if (!selected && alert) attron(COLOR_PAIR(3));
      mvaddnstr(row++, 0, line.c_str(), COLS - 1);
      if (selected) attroff(COLOR_PAIR(1) | A_BOLD);
      if (!selected && alert) attroff(COLOR_PAIR(3));
      ++line_index;
      if (end == std::string::npos) break;
      start = end + 1;
    }
    ++row;
    if (!s.activity.empty()) mvaddnstr(row++, 0, s.activity.c_str(), COLS - 1);
    if (!s.notice.empty()) {
      attron(COLOR_PAIR(3));
      mvaddnstr(row++, 0, ("notice: " + s.notice).c_str(), COLS - 1);
      attroff(COLOR_PAIR(3));
    }
    mvaddnstr(row++, 0,
              "arm: 1-9, n/TAB next, p previous   episode: S start, Z end, Y/P/F mark the last "
              "success/partial/failure   next press: A drc<->absolute",
              COLS - 1);
    mvaddnstr(row++, 0, "mode: H hold, G go, E e-stop, X reset e-stop   quit: q", COLS - 1);
    if (!s.key_help.empty()) mvaddnstr(row++, 0, s.key_help.c_str(), COLS - 1);
    if (log_lines_) {
      const std::vector<std::string> lines = log_lines_->last_formatted(kShownLogLines);
      if (!lines.empty()) ++row;
      for (std::string line : lines) {
        while (!line.empty() && line.back() == '\n') line.pop_back();
        mvaddnstr(row++, 0, ("log: " + line).c_str(), COLS - 1);
      }
    }
    refresh();
  }

  int ReadKey() override {
    const int key = getch();
    if (key == ERR) return -1;
    if (key == '\t') return 'n';
    return key;
  }

 private:
  static constexpr size_t kKeptLogLines = 50;
  static constexpr size_t kShownLogLines = 3;
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> log_lines_;
  std::unique_ptr<common::ScopedLogSink> log_route_;
};

class PlainScreen final : public Screen {
 public:
  explicit PlainScreen(std::ostream& out) : out_(out) {}

  void Draw(const v1::ArmsView& view, const SessionStatus& s) override {
    const std::string status = PlainStatusLine(s);
    // The status line changes with every handle movement; print it when its gist changes
    // (link, arm, pedal, re-grip, method, notice, activity) or once a second.
    const std::string gist =
        absl::StrCat(s.link_up, s.selected_arm, s.handle.pedal, s.handle.indexing,
                     MethodName(s.method), s.notice, s.activity, s.decay_rate, s.motion_scale);
    const int64_t now_ms = SteadyMs();
    if (gist != last_gist_ || now_ms - last_status_ms_ >= 1000) {
      out_ << status << "\n";
      last_gist_ = gist;
      last_status_ms_ = now_ms;
    }
    if (now_ms - last_arms_ms_ >= 5000 && view.arms_size() > 0) {
      for (const v1::ArmState& arm : view.arms()) {
        out_ << PlainArmLine(arm, arm.arm_id() == s.selected_arm) << "\n";
      }
      last_arms_ms_ = now_ms;
    }
    out_.flush();
  }

  int ReadKey() override { return -1; }

 private:
  std::ostream& out_;
  std::string last_gist_;
  int64_t last_status_ms_ = 0;
  int64_t last_arms_ms_ = 0;
};

}  // namespace

std::unique_ptr<Screen> MakeCursesScreen() { return std::make_unique<CursesScreen>(); }
std::unique_ptr<Screen> MakePlainScreen(std::ostream& out) {
  return std::make_unique<PlainScreen>(out);
}

}  // namespace drc::console
