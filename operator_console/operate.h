#ifndef DRC_OPERATOR_CONSOLE_OPERATE_H_
#define DRC_OPERATOR_CONSOLE_OPERATE_H_

// `drc-console operate`: the operator's live session on the Operator.Operate stream.
//
// The session sends an OperatorHello, then the handle as OperatorInput samples (at rate_hz
// while the pedal is held, and at once on device events), and shows the ArmsView the server
// streams back. Input comes from the keyboard, an evdev device, a replayed recording or the
// simulated expert; --record-input writes what was sent as a replayable recording. If the
// device disappears or the link drops, the pedal is released at once, the screen says why and
// the session reconnects by itself (backoff 0.25 s doubling to 4 s). With episodes > 0 it
// starts that many episodes on each arm (EpisodeRunner), waits for them to end, prints a
// summary (JSON with json) and exits.
//
// Lockstep (clock = "lockstep", arm_link.proto "Clocks"): the session is a barrier over its
// arms. It waits until every arm it answered last tick (and every arm it started an episode
// on) has reported its next state, then runs one tick for all of them at once: the episode
// runner's starts (sent synchronously, so they land between two steps), the expert's See and
// Act at simulated time tick x period_s, and one answer per waiting arm. Nothing depends on
// when a message arrived, so the same seeds give the same session.

#include <string>
#include <vector>

#include "client/server_client.h"
#include "operator_console/episode_runner.h"
#include "operator_console/evdev_input.h"
#include "operator_console/keyboard_input.h"
#include "operator_console/sim_expert.h"

namespace drc::console {

struct OperateOptions {
  client::ConnectionOptions connection;
  std::string console_name = "drc-console";
  // "keyboard", "evdev:PATH", "replay:FILE" or "sim-expert".
  std::string input = "keyboard";
  KeyboardConfig keyboard;
  EvdevConfig evdev;
  ExpertConfig expert;
  // Write every sample sent as a replayable recording (empty = none).
  std::string record_input;
  // Plain lines instead of the ncurses table (also when stdout is not a terminal).
  bool plain = false;
  // Camera window of the selected arm (needs a display and OpenCV highgui).
  bool view = false;
  // Watch only: no input is sent.
  bool watch_only = false;
  // Arms to drive / supervise; all_arms = every arm the server knows (at the first view).
  std::vector<std::string> arms;
  bool all_arms = false;
  // Method used by the expert and the episodes (the live keys change it per arm otherwise).
  v1::CorrectionMethod method = v1::CORRECTION_METHOD_DRC;
  // Samples per second while the pedal is held (>= 20: the arm drops input older than 100 ms).
  double rate_hz = 50.0;
  // The arms' --time-scale and control period (the expert thinks in simulated seconds).
  double time_scale = 1.0;
  double period_s = 0.1;
  // "wall", or "lockstep": the arms run --clock lockstep and the session answers each of their
  // steps; the expert's time is ticks x period_s (time_scale and rate_hz do not apply).
  std::string clock = "wall";
  // Episodes to run on each arm, then exit (0 = run until quit).
  int episodes = 0;
  EpisodePlan plan;
  // Print the summary as JSON.
  bool json = false;
  // Give up after this many wall seconds (0 = automatic with episodes, none without).
  double timeout_s = 0.0;
};

// INVALID_ARGUMENT naming the first bad option.
absl::Status ValidateOperateOptions(const OperateOptions& options);

// Runs the session until it is done (episodes, the end of a replay), `q`, SIGINT or SIGTERM.
// Returns the exit code: 0 done, 1 an error (printed), 2 timed out.
int RunOperate(const OperateOptions& options);

}  // namespace drc::console

#endif  // DRC_OPERATOR_CONSOLE_OPERATE_H_
