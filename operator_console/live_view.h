#ifndef DRC_OPERATOR_CONSOLE_LIVE_VIEW_H_
#define DRC_OPERATOR_CONSOLE_LIVE_VIEW_H_

// The operate session's screen: an ncurses table of every arm (task, mode, policy version,
// episode step and score, offset and decay, link latency, needs-attention, why), the selected
// arm highlighted, the input device and pedal state, the method / decay rate / motion scale and
// the keys that change them. Without a terminal (or with --plain) the same facts go out as
// plain lines: a status line when something changes and a line per arm every few seconds.
//
// The row and line builders are pure (tested); the screens own the terminal. Thread-safety:
// one thread draws and reads keys.

#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "drc/v1/operator.pb.h"
#include "operator_console/input_source.h"

namespace drc::console {

// Everything on the screen besides the arms.
struct SessionStatus {
  std::string server;
  std::string input;
  bool link_up = false;
  // Why the link is down, or what happened to it.
  std::string link_message;
  std::string selected_arm;
  HandleState handle;
  // The selected arm's parameters as the server reports them (never the console's own guess);
  // parameters_known is false until an arm is selected and in the view.
  bool parameters_known = false;
  v1::CorrectionMethod method = v1::CORRECTION_METHOD_DRC;
  double decay_rate = 0.05;
  double motion_scale = 1.0;
  // The arms' control period, for the decay rate's half-life.
  double period_s = 0.1;
  // The server's notice or the console's own (e.g. "device gone: pedal released").
  std::string notice;
  // What the simulated expert is doing, or the episode runner's progress.
  std::string activity;
  std::string key_help;
  uint64_t inputs_sent = 0;
};

// What a DRC decay rate r per control step of period_s means: "halves in 14 steps (1.4 s)";
// "never fades" for r = 0.
std::string DecayHalfLifeText(double decay_rate, double period_s);

std::vector<std::string> ArmColumns();
std::vector<std::string> ArmRowCells(const v1::ArmState& arm);
// "a1 harvest autonomous policy v3 episode a1-..-2 step 120 score - offset 4.2 mm s 0.61 ..."
std::string PlainArmLine(const v1::ArmState& arm, bool selected);
// "link up | arm a1 | pedal DOWN 12.0 mm | drc r=0.050 scale 1.00 | keyboard ..."
std::string PlainStatusLine(const SessionStatus& status);

class Screen {
 public:
  virtual ~Screen() = default;
  virtual void Draw(const v1::ArmsView& view, const SessionStatus& status) = 0;
  // A key typed since the last call, or -1.
  virtual int ReadKey() = 0;
};

// ncurses on the terminal; restores it when destroyed.
std::unique_ptr<Screen> MakeCursesScreen();
// Plain lines to `out` (no keys).
std::unique_ptr<Screen> MakePlainScreen(std::ostream& out);

}  // namespace drc::console

#endif  // DRC_OPERATOR_CONSOLE_LIVE_VIEW_H_
