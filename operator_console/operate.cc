#include "operator_console/operate.h"

#include <poll.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <deque>
#include <functional>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/synchronization/mutex.h"
#include "common/log.h"
#include "core/status_macros.h"
#include "operator_console/format.h"
#include "operator_console/input_encoder.h"
#include "operator_console/input_record.h"
#include "operator_console/live_view.h"
#include "operator_console/names.h"
#ifdef DRC_CONSOLE_HAVE_HIGHGUI
#include "operator_console/camera_view.h"
#endif

namespace drc::console {
namespace {

using nlohmann::json;

std::shared_ptr<spdlog::logger> Log() { return common::ComponentLogger("console"); }

// The decay-rate keys' range: from the default a press changes the rate by 25 %, and the lowest
// (a half-life of about 69 s at 10 Hz) is still a decay.
constexpr double kDefaultDecayRate = 0.05;
constexpr double kMinDecayRate = 0.001;
constexpr double kMaxDecayRate = 0.5;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

int64_t WallNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// One Operate stream at a time, opened on a thread of its own so that connecting never blocks
// the input loop. The loop writes inputs; the thread reads views.
class OperatorLink {
 public:
  OperatorLink(const client::ServerClient& client, v1::OperatorHello hello)
      : client_(client), hello_(std::move(hello)) {}
  ~OperatorLink() { Stop(); }

  // Starts connecting unless a stream is up or on its way.
  void Connect() {
    Stop();
    absl::MutexLock lock(&mu_);
    context_ = client_.StreamContext();
    connecting_ = true;
    reason_.clear();
    thread_ = std::thread([this, context = context_.get()] { Run(context); });
  }

  bool up() const { return up_; }
  bool connecting() const { return connecting_; }

  // False when the stream has broken (the reader thread reports why).
  bool Send(const v1::OperatorInput& input) {
    if (!up_) return false;
    v1::ConsoleToServer message;
    *message.mutable_input() = input;
    absl::MutexLock lock(&write_mu_);
    if (!up_ || !stream_->Write(message)) {
      up_ = false;
      return false;
    }
    return true;
  }

  std::optional<v1::ArmsView> TakeView() {
    absl::MutexLock lock(&mu_);
    std::optional<v1::ArmsView> view = std::move(view_);
    view_.reset();
    return view;
  }

  // TakeView, waiting up to `timeout` for a view (or the stream's end).
  std::optional<v1::ArmsView> WaitView(std::chrono::milliseconds timeout) {
    absl::MutexLock lock(&mu_);
    const absl::Time deadline = absl::Now() + absl::FromChrono(timeout);
    while (!view_.has_value() && !ended_) {
      if (view_arrived_.WaitWithDeadline(&mu_, deadline)) break;  // timed out
    }
    std::optional<v1::ArmsView> view = std::move(view_);
    view_.reset();
    return view;
  }

  std::string reason() const {
    absl::MutexLock lock(&mu_);
    return reason_;
  }
  // The status code the last stream ended with.
  absl::StatusCode code() const {
    absl::MutexLock lock(&mu_);
    return code_;
  }

  // Whether the stream has ended since the last call (and the thread is done).
  bool TakeEnded() {
    if (!ended_) return false;
    ended_ = false;
    return true;
  }

  void Stop() {
    {
      absl::MutexLock lock(&mu_);
      if (context_) context_->TryCancel();
    }
    if (thread_.joinable()) thread_.join();
    absl::MutexLock lock(&mu_);
    stream_.reset();
    context_.reset();
    up_ = false;
    connecting_ = false;
  }

 private:
  void Run(grpc::ClientContext* context) {
    std::unique_ptr<grpc::ClientReaderWriter<v1::ConsoleToServer, v1::ArmsView>> stream =
        client_.operator_stub().Operate(context);
    v1::ConsoleToServer hello;
    *hello.mutable_hello() = hello_;
    bool ok = stream->Write(hello);
    if (ok) {
      stream_ = std::move(stream);
      up_ = true;
      connecting_ = false;
      v1::ArmsView view;
      while (stream_->Read(&view)) {
        {
          absl::MutexLock lock(&mu_);
          view_ = view;
        }
        view_arrived_.SignalAll();
      }
      up_ = false;
      // Finish only once no Write is under way on the other thread.
      grpc::Status status;
      {
        absl::MutexLock writing(&write_mu_);
        status = stream_->Finish();
      }
      absl::MutexLock lock(&mu_);
      reason_ = status.ok() ? "the server closed the stream"
                            : client::DescribeError(client::FromGrpc(status));
      code_ = client::FromGrpc(status).code();
    } else {
      grpc::Status status = stream->Finish();
      absl::MutexLock lock(&mu_);
      reason_ = client::DescribeError(client::FromGrpc(status));
      code_ = client::FromGrpc(status).code();
    }
    connecting_ = false;
    {
      absl::MutexLock lock(&mu_);
      ended_ = true;
    }
    view_arrived_.SignalAll();
  }

  const client::ServerClient& client_;
  v1::OperatorHello hello_;
  mutable absl::Mutex mu_;
  absl::Mutex write_mu_;
  std::unique_ptr<grpc::ClientContext> context_;
  std::unique_ptr<grpc::ClientReaderWriter<v1::ConsoleToServer, v1::ArmsView>> stream_;
  std::thread thread_;
  std::atomic<bool> up_{false};
  std::atomic<bool> connecting_{false};
  std::atomic<bool> ended_{false};
  std::optional<v1::ArmsView> view_ ABSL_GUARDED_BY(mu_);
  absl::CondVar view_arrived_;
  std::string reason_ ABSL_GUARDED_BY(mu_);
  absl::StatusCode code_ ABSL_GUARDED_BY(mu_) = absl::StatusCode::kOk;
};

// The refusals that retrying cannot change, with what to do about them; OK for the others.
absl::Status PermanentRefusal(absl::StatusCode code, const std::string& reason) {
  if (code == absl::StatusCode::kUnauthenticated) {
    return absl::UnauthenticatedError(
        absl::StrCat(reason,
                     " (the server does not know this token: pass one from its tokens file with "
                     "--token or --token-file)"));
  }
  if (code == absl::StatusCode::kPermissionDenied) {
    return absl::PermissionDeniedError(
        absl::StrCat(reason,
                     " (operate drives arms with an operator or admin token; a viewer token may "
                     "only watch: --watch-only)"));
  }
  return absl::OkStatus();
}

// How long a session waits for an arm it was told to use (--arm) to appear on the server
// before it gives up: long enough for an arm started at the same time to say hello.
constexpr int64_t kUnknownArmGraceNs = 10'000'000'000;

// Unary calls made off the input loop (a slow server must not delay the handle), in order.
class CallQueue {
 public:
  CallQueue() : thread_([this] { Run(); }) {}
  ~CallQueue() {
    {
      absl::MutexLock lock(&mu_);
      stopping_ = true;
    }
    cv_.SignalAll();
    thread_.join();
  }
  void Post(std::function<void()> call) {
    {
      absl::MutexLock lock(&mu_);
      calls_.push_back(std::move(call));
    }
    cv_.SignalAll();
  }

 private:
  void Run() {
    while (true) {
      std::function<void()> call;
      {
        absl::MutexLock lock(&mu_);
        while (!stopping_ && calls_.empty()) cv_.Wait(&mu_);
        if (calls_.empty()) return;
        call = std::move(calls_.front());
        calls_.pop_front();
      }
      call();
    }
  }

  absl::Mutex mu_;
  absl::CondVar cv_;
  std::deque<std::function<void()>> calls_ ABSL_GUARDED_BY(mu_);
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  std::thread thread_;
};

class Session {
 public:
  Session(const OperateOptions& options, std::unique_ptr<client::ServerClient> client)
      : options_(options), client_(std::move(client)) {}

  int Run();

 private:
  // One arm the next lockstep tick waits for: its telemetry must move past `clock_step` (the
  // step answered), or, for an arm just told to start, show an episode other than `episode_id`.
  struct Awaited {
    uint64_t clock_step = 0;
    std::string episode_id;
    bool starting = false;
  };

  absl::Status Setup();
  int RunLockstep();
  bool LockstepTickReady(const std::map<std::string, Awaited>& awaited) const;
  bool lockstep() const { return options_.clock == "lockstep"; }
  void OnView(const v1::ArmsView& view, int64_t now_ns);
  void HandleKey(int key);
  void SelectArm(const std::string& arm_id, const std::string& why);
  void ChangeParameters(const std::function<void(v1::ArmParameters&)>& change);
  void Command(const v1::CommandArmRequest& request, const std::string& what);
  // A notice stays on the screen for five seconds.
  void Notice(std::string text) {
    status_.notice = std::move(text);
    notice_until_ns_ = WallNs() + 5'000'000'000;
  }
  double SimTime(int64_t now_ns) const { return (now_ns - start_ns_) * 1e-9 * options_.time_scale; }
  const v1::ArmState* SelectedArm() const;
  // The selected arm's method, decay rate and motion scale as its telemetry reports them
  // (through the server), for the screen.
  void ShowSelectedParameters();
  // After a view: fails the session (fatal_) when an arm named with --arm is still unknown to
  // the server kUnknownArmGraceNs after the first view, and says which named arms are offline.
  void CheckNamedArms(int64_t now_ns);
  int Finish(int code);
  // The runner is done: the exit code, with its error printed when it gave up on an arm.
  int FinishEpisodes();
  json Summary();

  OperateOptions options_;
  std::unique_ptr<client::ServerClient> client_;
  std::unique_ptr<OperatorLink> link_;
  std::unique_ptr<InputSource> source_;
  ReplaySource* replay_ = nullptr;
  std::unique_ptr<SimExpert> expert_;
  // 'A': the method the operator's next presses use (UNSPECIFIED until A is first pressed:
  // the arm's own). The arm takes it when the pedal goes down and records it with every step.
  v1::CorrectionMethod press_method_ = v1::CORRECTION_METHOD_UNSPECIFIED;
  std::unique_ptr<InputRecorder> recorder_;
  std::unique_ptr<EpisodeRunner> runner_;
  std::unique_ptr<Screen> screen_;
#ifdef DRC_CONSOLE_HAVE_HIGHGUI
  std::unique_ptr<CameraView> camera_;
#endif
  std::unique_ptr<CallQueue> calls_;
  InputEncoder encoder_;
  SessionStatus status_;
  v1::ArmsView view_;
  bool have_view_ = false;
  // The named arms (--arm) were all seen on the server; when the first view came; and an
  // error that ends the session (a named arm the server does not know).
  bool named_arms_seen_ = false;
  int64_t first_view_ns_ = 0;
  absl::Status fatal_ = absl::OkStatus();
  int64_t start_ns_ = 0;
  int64_t notice_until_ns_ = 0;
  std::optional<int64_t> origin_ns_;
  std::string last_server_notice_;
  // The newest episode seen on each arm (the one an outcome key marks).
  std::map<std::string, std::string> last_episode_;
  // Episodes started from the view with `S` (scene seeds --seed, --seed + 1, ...).
  uint64_t view_starts_ = 0;
  // The pedal went down on an arm with no episode running: said once per press.
  bool idle_press_noticed_ = false;
  absl::Mutex results_mu_;
  std::vector<std::pair<std::string, absl::Status>> command_results_ ABSL_GUARDED_BY(results_mu_);
  std::vector<EndedEpisode> ended_;
};

absl::Status Session::Setup() {
  const std::string& input = options_.input;
  if (input == "keyboard") {
    source_ = std::make_unique<KeyboardSource>(options_.keyboard);
    status_.key_help = KeyboardSource::KeyHelp();
  } else if (absl::StartsWith(input, "evdev:")) {
    DRC_ASSIGN_OR_RETURN(std::unique_ptr<EvdevSource> evdev,
                         EvdevSource::Open(input.substr(6), options_.evdev));
    source_ = std::move(evdev);
  } else if (absl::StartsWith(input, "replay:")) {
    DRC_ASSIGN_OR_RETURN(std::unique_ptr<ReplaySource> replay, ReplaySource::Load(input.substr(7)));
    replay_ = replay.get();
    source_ = std::move(replay);
  } else if (input == "sim-expert") {
    DRC_RETURN_IF_ERROR(options_.expert.Validate());
    expert_ =
        std::make_unique<SimExpert>(options_.expert, options_.method,
                                    options_.all_arms ? std::vector<std::string>() : options_.arms);
  } else {
    return absl::InvalidArgumentError(absl::StrCat(
        "unknown --input '", input, "' (keyboard, evdev:PATH, replay:FILE, sim-expert)"));
  }
  status_.input =
      expert_
          ? absl::StrCat(
                "simulated expert (", MethodName(options_.method),
                lockstep() ? ", lockstep" : absl::StrCat(", time scale ", options_.time_scale), ")")
          : source_->Describe();
  if (!options_.record_input.empty()) {
    DRC_ASSIGN_OR_RETURN(std::unique_ptr<InputRecorder> recorder,
                         InputRecorder::Create(options_.record_input, status_.input));
    recorder_ = std::move(recorder);
  }
  if (options_.episodes > 0 && !options_.all_arms) {
    runner_ = std::make_unique<EpisodeRunner>(options_.plan, options_.arms, options_.period_s,
                                              options_.time_scale, lockstep());
  }
  if (!options_.arms.empty()) status_.selected_arm = options_.arms.front();
  const bool terminal = ::isatty(STDOUT_FILENO) && ::isatty(STDIN_FILENO);
  if (options_.plain || !terminal) {
    screen_ = MakePlainScreen(options_.json ? std::cerr : std::cout);
  } else {
    screen_ = MakeCursesScreen();
  }
  if (options_.view) {
#ifdef DRC_CONSOLE_HAVE_HIGHGUI
    absl::StatusOr<std::unique_ptr<CameraView>> camera = OpenCameraView();
    if (camera.ok()) {
      camera_ = *std::move(camera);
    } else {
      Notice(absl::StrCat(camera.status().message(), "; continuing without the camera view"));
    }
#else
    Notice("--view: this build has no OpenCV highgui; continuing without the camera view");
#endif
  }
  v1::OperatorHello hello;
  hello.set_console_name(options_.console_name);
  hello.set_watch_only(options_.watch_only);
  hello.set_want_frames(options_.view);
  if (lockstep()) {
    for (const std::string& arm : options_.arms) hello.add_lockstep_arms(arm);
  }
  link_ = std::make_unique<OperatorLink>(*client_, hello);
  calls_ = std::make_unique<CallQueue>();
  status_.server = options_.connection.server;
  return absl::OkStatus();
}

const v1::ArmState* Session::SelectedArm() const {
  for (const v1::ArmState& arm : view_.arms()) {
    if (arm.arm_id() == status_.selected_arm) return &arm;
  }
  return nullptr;
}

void Session::CheckNamedArms(int64_t now_ns) {
  if (named_arms_seen_ || options_.all_arms || options_.arms.empty()) return;
  if (first_view_ns_ == 0) first_view_ns_ = now_ns;
  std::vector<std::string> unknown, offline, known;
  for (const v1::ArmState& arm : view_.arms()) known.push_back(arm.arm_id());
  for (const std::string& name : options_.arms) {
    const auto it = std::find_if(view_.arms().begin(), view_.arms().end(),
                                 [&](const v1::ArmState& a) { return a.arm_id() == name; });
    if (it == view_.arms().end()) {
      unknown.push_back(name);
    } else if (!it->connected()) {
      offline.push_back(name);
    }
  }
  if (unknown.empty()) {
    named_arms_seen_ = true;
    if (!offline.empty()) {
      Notice(absl::StrCat(absl::StrJoin(offline, ", "),
                          offline.size() == 1 ? " is known but not connected: waiting for it"
                                              : " are known but not connected: waiting for them"));
    }
    return;
  }
  if (now_ns - first_view_ns_ < kUnknownArmGraceNs) return;
  fatal_ = absl::NotFoundError(
      absl::StrCat("no arm ", absl::StrJoin(unknown, ", "), " on the server after ",
                   kUnknownArmGraceNs / 1'000'000'000,
                   " s (it knows: ", known.empty() ? "no arms" : absl::StrJoin(known, ", "),
                   "); start drc-arm --arm-id with that id, or name a known arm with --arm"));
}

void Session::ShowSelectedParameters() {
  const v1::ArmState* arm = SelectedArm();
  if (arm == nullptr) {
    status_.parameters_known = false;
    return;
  }
  status_.period_s = options_.period_s;
  // What the arm reports it runs with; the server's record only for an arm that does not say.
  const v1::ArmParameters& reported = ReportedParameters(*arm);
  status_.parameters_known = reported.method() != v1::CORRECTION_METHOD_UNSPECIFIED;
  status_.method = reported.method();
  status_.decay_rate = reported.decay_rate();
  status_.motion_scale = reported.motion_scale();
}

void Session::SelectArm(const std::string& arm_id, const std::string& why) {
  if (arm_id == status_.selected_arm) return;
  const std::string previous = status_.selected_arm;
  status_.selected_arm = arm_id;
  // Only a pedal that was down is released on the previous arm; say so only then.
  const bool was_down = status_.handle.pedal;
  if (source_) source_->ForceRelease();
  Notice(absl::StrCat(
      why, "selected ", arm_id,
      previous.empty() || !was_down ? "" : absl::StrCat(" (pedal released on ", previous, ")")));
}

void Session::Command(const v1::CommandArmRequest& request, const std::string& what) {
  calls_->Post([this, request, what] {
    absl::Status status = client_->CommandArm(request);
    absl::MutexLock lock(&results_mu_);
    command_results_.emplace_back(what, status);
  });
}

void Session::ChangeParameters(const std::function<void(v1::ArmParameters&)>& change) {
  const v1::ArmState* arm = SelectedArm();
  if (arm == nullptr) {
    Notice("no arm selected");
    return;
  }
  // A change starts from what the arm runs with (its telemetry), so the fields a key does not
  // touch keep the arm's values; the server's record may never have been set (all zero), and
  // sending it back would, say, set the decay rate to 0 when only the scale was meant.
  const bool reported = arm->telemetry().has_parameters();
  v1::ArmParameters parameters = ReportedParameters(*arm);
  parameters.set_arm_id(arm->arm_id());
  if (!reported) {
    // An arm that does not report its parameters: the arm's defaults for what was never set.
    if (parameters.method() == v1::CORRECTION_METHOD_UNSPECIFIED) {
      parameters.set_method(v1::CORRECTION_METHOD_DRC);
    }
    if (!(parameters.decay_rate() > 0.0)) parameters.set_decay_rate(kDefaultDecayRate);
    if (!(parameters.motion_scale() > 0.0)) parameters.set_motion_scale(1.0);
  }
  change(parameters);
  calls_->Post([this, parameters] {
    absl::StatusOr<v1::ArmParameters> set = client_->SetArmParameters(parameters);
    absl::MutexLock lock(&results_mu_);
    command_results_.emplace_back(
        absl::StrFormat("%s: %s r=%.3f scale %.2f", parameters.arm_id(),
                        MethodName(parameters.method()), parameters.decay_rate(),
                        parameters.motion_scale()),
        set.status());
  });
}

void Session::HandleKey(int key) {
  if (source_ && source_->OnKey(key)) return;
  const int arms = view_.arms_size();
  auto select_index = [&](int index) {
    if (index >= 0 && index < arms) SelectArm(view_.arms(index).arm_id(), "");
  };
  int current = -1;
  for (int i = 0; i < arms; ++i) {
    if (view_.arms(i).arm_id() == status_.selected_arm) current = i;
  }
  switch (key) {
    case 'q':
      g_stop = true;
      return;
    case 'n':
      if (arms > 0) select_index((current + 1) % arms);
      return;
    case 'p':
      if (arms > 0) select_index((current - 1 + arms) % arms);
      return;
    case 'm':
      ChangeParameters([](v1::ArmParameters& p) {
        switch (p.method()) {
          case v1::CORRECTION_METHOD_DRC:
            p.set_method(v1::CORRECTION_METHOD_ABSOLUTE);
            break;
          case v1::CORRECTION_METHOD_ABSOLUTE:
            p.set_method(v1::CORRECTION_METHOD_TELEOP);
            break;
          default:
            p.set_method(v1::CORRECTION_METHOD_DRC);
            break;
        }
      });
      return;
    case '[':
    case ']':
      // Steps of 25 %, like the motion scale: from any positive rate the keys never reach 0
      // (an offset that never fades); the notice says what the new rate means.
      ChangeParameters([this, key](v1::ArmParameters& p) {
        const double rate = p.decay_rate() > 0.0 ? p.decay_rate() : kDefaultDecayRate;
        p.set_decay_rate(
            std::clamp(key == ']' ? rate * 1.25 : rate / 1.25, kMinDecayRate, kMaxDecayRate));
        Notice(absl::StrCat("decay rate ", absl::StrFormat("%.4f", p.decay_rate()), ": ",
                            DecayHalfLifeText(p.decay_rate(), options_.period_s),
                            p.decay_rate() <= kMinDecayRate ? " (the lowest the keys set)" : ""));
      });
      return;
    case '-':
    case '=':
    case '+':
      ChangeParameters([key](v1::ArmParameters& p) {
        const double scale = p.motion_scale() > 0.0 ? p.motion_scale() : 1.0;
        p.set_motion_scale(std::clamp(key == '-' ? scale / 1.25 : scale * 1.25, 0.1, 10.0));
      });
      return;
    case 'A': {
      // Switch the next correction between the arm's method and the other of drc / absolute.
      const v1::ArmState* arm = nullptr;
      for (const v1::ArmState& state : view_.arms()) {
        if (state.arm_id() == status_.selected_arm) arm = &state;
      }
      // The arm's own method is the server's record of its parameters (samples do not change
      // it); switching back sends it explicitly, since the arm keeps the last method it got.
      const v1::CorrectionMethod own =
          arm != nullptr && arm->parameters().method() != v1::CORRECTION_METHOD_UNSPECIFIED
              ? arm->parameters().method()
              : v1::CORRECTION_METHOD_DRC;
      const v1::CorrectionMethod other = own == v1::CORRECTION_METHOD_ABSOLUTE
                                             ? v1::CORRECTION_METHOD_DRC
                                             : v1::CORRECTION_METHOD_ABSOLUTE;
      press_method_ = press_method_ == other ? own : other;
      Notice(absl::StrCat("next press: ", MethodName(press_method_),
                          press_method_ == own ? " (the arm's own)" : " (A switches back)",
                          "; it applies from the pedal going down"));
      return;
    }
    case 'Y':
    case 'P':
    case 'F': {
      // The operator's judgement of the selected arm's newest episode (once it has ended).
      auto found = last_episode_.find(status_.selected_arm);
      if (found == last_episode_.end()) return;
      const std::string episode_id = found->second;
      const std::string outcome = key == 'Y' ? "success" : key == 'P' ? "partial" : "failure";
      calls_->Post([this, episode_id, outcome] {
        absl::StatusOr<v1::EpisodeSummary> marked = client_->MarkEpisode(episode_id, outcome);
        absl::MutexLock lock(&results_mu_);
        command_results_.emplace_back(absl::StrCat(episode_id, " marked ", outcome),
                                      marked.status());
      });
      return;
    }
    case 'S':
    case 'Z': {
      // Start an episode on the selected arm, or end the one it runs (outcome "aborted"). The
      // arm keeps the method, decay rate and scale it runs with (what the keys set).
      if (runner_) {
        Notice(
            "this session's --episodes starts and ends the episodes; S and Z are for a session "
            "without it");
        return;
      }
      const v1::ArmState* arm = SelectedArm();
      if (arm == nullptr) {
        Notice("no arm selected");
        return;
      }
      const std::string& running = arm->telemetry().episode_id();
      if (key == 'S' && !running.empty()) {
        Notice(absl::StrCat(arm->arm_id(), " is running episode ", running, "; Z ends it"));
        return;
      }
      if (key == 'Z' && running.empty()) {
        Notice(absl::StrCat("no episode is running on ", arm->arm_id(), "; S starts one"));
        return;
      }
      v1::CommandArmRequest request;
      request.set_arm_id(arm->arm_id());
      v1::EpisodeCommand* episode = request.mutable_episode();
      std::string what;
      if (key == 'S') {
        const EpisodePlan& plan = options_.plan;
        episode->set_command(v1::EpisodeCommand::COMMAND_START);
        episode->set_seed(plan.seed + view_starts_++);
        episode->set_dataset_tag(plan.dataset_tag);
        episode->set_round(plan.round);
        episode->set_object(plan.object);
        episode->set_label(plan.label.empty() ? "operate" : plan.label);
        episode->set_time_limit_s(plan.time_limit_s);
        what =
            absl::StrCat(arm->arm_id(), ": starting an episode (scene seed ", episode->seed(), ")");
      } else {
        episode->set_command(v1::EpisodeCommand::COMMAND_ABORT);
        what = absl::StrCat(arm->arm_id(), ": ending episode ", running, " (aborted)");
      }
      Command(request, what);
      return;
    }
    case 'H':
    case 'G':
    case 'E':
    case 'X': {
      if (status_.selected_arm.empty()) return;
      v1::CommandArmRequest request;
      request.set_arm_id(status_.selected_arm);
      v1::ModeCommand::Command command = key == 'H'   ? v1::ModeCommand::COMMAND_HOLD
                                         : key == 'G' ? v1::ModeCommand::COMMAND_RESUME
                                         : key == 'E' ? v1::ModeCommand::COMMAND_ESTOP
                                                      : v1::ModeCommand::COMMAND_RESET_ESTOP;
      request.mutable_mode()->set_command(command);
      request.mutable_mode()->set_reason("operator key in drc-console");
      Command(request, absl::StrCat(status_.selected_arm, ": ",
                                    key == 'H'   ? "hold"
                                    : key == 'G' ? "resume"
                                    : key == 'E' ? "e-stop"
                                                 : "e-stop reset"));
      return;
    }
    default:
      if (key >= '1' && key <= '9') select_index(key - '1');
      return;
  }
}

void Session::OnView(const v1::ArmsView& view, int64_t now_ns) {
  view_ = view;
  have_view_ = true;
  CheckNamedArms(now_ns);
  for (const v1::ArmState& arm : view.arms()) {
    if (!arm.telemetry().episode_id().empty()) {
      last_episode_[arm.arm_id()] = arm.telemetry().episode_id();
    }
  }
  if (!view.notice().empty() && view.notice() != last_server_notice_) Notice(view.notice());
  last_server_notice_ = view.notice();
  if (options_.all_arms && options_.episodes > 0 && !runner_) {
    std::vector<std::string> arms;
    for (const v1::ArmState& arm : view.arms()) {
      if (arm.connected()) arms.push_back(arm.arm_id());
    }
    if (!arms.empty()) {
      runner_ = std::make_unique<EpisodeRunner>(options_.plan, arms, options_.period_s,
                                                options_.time_scale);
    }
  }
  if (status_.selected_arm.empty() && view.arms_size() > 0) {
    SelectArm(view.arms(0).arm_id(), "");
  }
  if (runner_) {
    for (const v1::CommandArmRequest& request : runner_->OnView(view, now_ns)) {
      const std::string arm = request.arm_id();
      calls_->Post([this, request, arm] {
        absl::Status status = client_->CommandArm(request);
        absl::MutexLock lock(&results_mu_);
        command_results_.emplace_back("start:" + arm, status);
      });
    }
    for (EndedEpisode& ended : runner_->TakeEnded()) {
      Log()->info("episode {} on {} ended (score {})", ended.episode_id, ended.arm_id,
                  ended.last_score);
      ended_.push_back(std::move(ended));
    }
    status_.activity = runner_->Progress();
    if (!origin_ns_ && runner_->first_start_wall_ns()) origin_ns_ = runner_->first_start_wall_ns();
  }
  if (expert_) expert_->See(SimTime(now_ns), view);
#ifdef DRC_CONSOLE_HAVE_HIGHGUI
  if (camera_) {
    if (const v1::ArmState* arm = SelectedArm()) camera_->Show(*arm);
  }
#endif
}

json Session::Summary() {
  json episodes = json::array();
  std::map<std::string, std::vector<v1::EpisodeSummary>> per_arm;
  for (const EndedEpisode& ended : ended_) {
    // The server stores the end event shortly after the arm reports it; wait for it.
    std::optional<v1::EpisodeSummary> summary;
    for (int attempt = 0; attempt < 50; ++attempt) {
      absl::StatusOr<v1::GetEpisodeResponse> got = client_->GetEpisode(ended.episode_id, false);
      if (got.ok() && got->episode().ended()) {
        summary = got->episode();
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    json row{{"arm_id", ended.arm_id},
             {"episode_id", ended.episode_id},
             {"seed", ended.seed},
             {"wall_s", (ended.ended_wall_ns - ended.started_wall_ns) * 1e-9}};
    if (summary) {
      row["score"] = summary->score();
      row["outcome"] = summary->outcome();
      row["step_count"] = summary->step_count();
      row["intervention_steps"] = summary->intervention_steps();
      row["intervention_rate"] = summary->intervention_rate();
      per_arm[ended.arm_id].push_back(*summary);
    } else {
      row["score"] = ended.last_score;
      row["stored"] = false;
    }
    episodes.push_back(std::move(row));
  }
  json arms = json::object();
  std::vector<std::string> arm_ids = runner_ ? runner_->arm_ids() : options_.arms;
  for (const std::string& arm : arm_ids) {
    const std::vector<v1::EpisodeSummary>& rows = per_arm[arm];
    double score = 0.0, full = 0.0, rate = 0.0;
    for (const v1::EpisodeSummary& s : rows) {
      score += s.score();
      full += s.score() >= 1.0 ? 1.0 : 0.0;
      rate += s.intervention_rate();
    }
    const double n = rows.empty() ? 1.0 : static_cast<double>(rows.size());
    json entry{{"episodes", rows.size()},
               {"mean_score", score / n},
               {"full_success_fraction", full / n},
               {"mean_intervention_rate", rate / n}};
    if (expert_) {
      auto it = expert_->load().find(arm);
      const ArmLoad load = it == expert_->load().end() ? ArmLoad() : it->second;
      entry["pedal_held_sim_s"] = load.pressed_s;
      entry["pedal_held_sim_s_by_phase"] = load.pressed_s_by_phase;
      entry["presses"] = load.presses;
      entry["waiting_sim_s"] = load.waiting_s;
    }
    arms[arm] = std::move(entry);
  }
  json out{{"method", MethodName(options_.method)},
           {"input", options_.input},
           {"clock", options_.clock},
           {"time_scale", options_.time_scale},
           {"episodes", std::move(episodes)},
           {"arms", std::move(arms)}};
  if (expert_) {
    const ExpertConfig& c = options_.expert;
    out["expert"] = json{{"idle_sim_s", expert_->idle_s()},
                         {"switching_sim_s", expert_->switching_s()},
                         {"config",
                          {{"reaction_delay_s", c.reaction_delay_s},
                           {"max_hand_speed_mps", c.max_hand_speed_mps},
                           {"max_hand_rate_radps", c.max_hand_rate_radps},
                           {"hand_gain_per_s", c.hand_gain_per_s},
                           {"hand_noise_m", c.hand_noise_m},
                           {"perception_noise_m", c.perception_noise_m},
                           {"tolerance_m", c.tolerance_m},
                           {"settle_s", c.settle_s},
                           {"switch_cost_s", c.switch_cost_s},
                           {"attention_threshold", c.attention_threshold},
                           {"engage_still_s", c.engage_still_s},
                           {"handle_range_m", c.handle_range_m},
                           {"clutch_s", c.clutch_s},
                           {"gripper_time_s", c.gripper_time_s},
                           {"escalate_after_s", c.escalate_after_s},
                           {"drc_patience_s", c.drc_patience_s},
                           {"drc_counts_policy_motion", c.drc_counts_policy_motion},
                           {"regrip_keeps_settle", c.regrip_keeps_settle},
                           {"regrip_by_indexing", c.regrip_by_indexing},
                           {"jaws_shut_below", c.jaws_shut_below},
                           {"drc_patience_excludes_gripper", c.drc_patience_excludes_gripper},
                           {"drc_gripper_takeover_as_absolute", c.drc_gripper_takeover_as_absolute},
                           {"confirm_failing_s", c.confirm_failing_s},
                           {"seed", c.seed}}}};
  }
  return out;
}

int Session::FinishEpisodes() {
  if (runner_->error().ok()) return Finish(0);
  const absl::Status error = runner_->error();
  Finish(1);
  std::cerr << "error: " << client::DescribeError(error) << "\n";
  return 1;
}

int Session::Finish(int code) {
  // Let go everywhere before leaving.
  if (link_ && link_->up()) {
    for (int i = 0; i < 3; ++i) {
      for (const v1::OperatorInput& input :
           encoder_.Encode("", HandleState(), SendParams(), WallNs(), true)) {
        link_->Send(input);
      }
    }
  }
  if (recorder_) (void)recorder_->Flush();
  screen_.reset();
  if (link_) link_->Stop();
  if (code == 0 && runner_) {
    const json summary = Summary();
    if (options_.json) {
      std::cout << summary.dump(2) << std::endl;
    } else {
      Table table({"ARM", "EPISODE", "SEED", "SCORE", "OUTCOME", "STEPS", "HELD", "RATE"});
      for (const json& row : summary["episodes"]) {
        table.AddRow({row["arm_id"].get<std::string>(), row["episode_id"].get<std::string>(),
                      absl::StrCat(row["seed"].get<uint64_t>()),
                      ScoreText(row["score"].get<double>()), row.value("outcome", "-"),
                      absl::StrCat(row.value("step_count", 0u)),
                      absl::StrCat(row.value("intervention_steps", 0u)),
                      absl::StrFormat("%.3f", row.value("intervention_rate", 0.0))});
      }
      std::cout << table.Render();
      for (const auto& [arm, entry] : summary["arms"].items()) {
        std::cout << absl::StrFormat(
            "%s: mean score %.3f, full success %.3f, intervention rate %.3f", arm,
            entry["mean_score"].get<double>(), entry["full_success_fraction"].get<double>(),
            entry["mean_intervention_rate"].get<double>());
        if (entry.contains("pedal_held_sim_s")) {
          std::cout << absl::StrFormat(", pedal held %.1f s, %d presses, waiting %.1f s",
                                       entry["pedal_held_sim_s"].get<double>(),
                                       entry["presses"].get<int>(),
                                       entry["waiting_sim_s"].get<double>());
        }
        std::cout << "\n";
      }
      if (summary.contains("expert")) {
        std::cout << absl::StrFormat("expert: idle %.1f s, switching %.1f s (simulated)\n",
                                     summary["expert"]["idle_sim_s"].get<double>(),
                                     summary["expert"]["switching_sim_s"].get<double>());
      }
    }
  }
  return code;
}

int Session::Run() {
  if (absl::Status status = Setup(); !status.ok()) {
    screen_.reset();
    std::cerr << "error: " << client::DescribeError(status) << "\n";
    return 1;
  }
  if (lockstep()) return RunLockstep();
  start_ns_ = WallNs();
  double timeout_s = options_.timeout_s;
  if (timeout_s <= 0.0 && options_.episodes > 0) {
    const double limit_s = options_.plan.time_limit_s > 0.0 ? options_.plan.time_limit_s : 60.0;
    timeout_s = options_.episodes * (limit_s / options_.time_scale + 15.0) + 30.0;
  }
  const int64_t tick_ns = static_cast<int64_t>(1e9 / options_.rate_hz);
  int64_t next_tick_ns = start_ns_;
  int64_t next_connect_ns = start_ns_;
  int64_t backoff_ns = 250'000'000;
  int64_t next_reopen_ns = 0;
  int64_t next_draw_ns = 0;
  bool device_ok = true;
  bool was_up = false;
  link_->Connect();

  while (!g_stop) {
    int64_t now_ns = WallNs();
    // Sleep until the next tick, or less when the device has something to say.
    const int wait_ms = static_cast<int>(std::max<int64_t>(0, (next_tick_ns - now_ns) / 1000000));
    if (source_ && source_->fd() >= 0) {
      pollfd fds{source_->fd(), POLLIN, 0};
      ::poll(&fds, 1, wait_ms);
    } else if (wait_ms > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(wait_ms));
    }
    now_ns = WallNs();
    const bool tick = now_ns >= next_tick_ns;
    if (tick) next_tick_ns = std::max(next_tick_ns + tick_ns, now_ns - tick_ns);

    // The link.
    if (link_->TakeEnded() || (was_up && !link_->up() && !link_->connecting())) {
      if (absl::Status refused = PermanentRefusal(link_->code(), link_->reason()); !refused.ok()) {
        Finish(1);
        std::cerr << "error: " << refused.message() << "\n";
        return 1;
      }
      if (was_up) {
        Notice(
            absl::StrCat("server link lost (", link_->reason(), "): pedal released, reconnecting"));
        Log()->warn("link lost: {}", link_->reason());
      } else {
        Notice(absl::StrCat("cannot reach the server (", link_->reason(), "), retrying"));
      }
      was_up = false;
      if (source_) source_->ForceRelease();
      if (expert_) expert_->ForceRelease(SimTime(now_ns));
      encoder_.Reset();
      next_connect_ns = now_ns + backoff_ns;
      backoff_ns = std::min<int64_t>(backoff_ns * 2, 4'000'000'000);
      link_->Stop();
    }
    if (!link_->up() && !link_->connecting() && now_ns >= next_connect_ns) link_->Connect();
    if (link_->up() && !was_up) {
      was_up = true;
      backoff_ns = 250'000'000;
      if (absl::StrContains(status_.notice, "server")) Notice("server link up");
    }
    status_.link_up = link_->up();
    status_.link_message = link_->up() ? "" : link_->reason();

    if (std::optional<v1::ArmsView> view = link_->TakeView()) OnView(*view, now_ns);
    if (!fatal_.ok()) {
      Finish(1);
      std::cerr << "error: " << client::DescribeError(fatal_) << "\n";
      return 1;
    }
    {
      absl::MutexLock lock(&results_mu_);
      for (const auto& [what, result] : command_results_) {
        if (absl::StartsWith(what, "start:")) {
          if (runner_) runner_->CommandResult(what.substr(6), result, now_ns);
          if (!result.ok())
            Notice(absl::StrCat("starting an episode on ", what.substr(6),
                                " failed: ", client::DescribeError(result)));
        } else {
          Notice(result.ok() ? what
                             : absl::StrCat(what, " failed: ", client::DescribeError(result)));
        }
      }
      command_results_.clear();
    }
    for (int key = screen_->ReadKey(); key != -1; key = screen_->ReadKey()) HandleKey(key);

    // Where recording and replay count time from.
    if (!origin_ns_ && !runner_ && !(options_.all_arms && options_.episodes > 0) && was_up) {
      origin_ns_ = now_ns;
    }
    if (replay_ && origin_ns_ && !replay_->has_origin()) replay_->SetOrigin(*origin_ns_);

    // The handle.
    HandleState handle;
    std::string target = status_.selected_arm;
    bool replay_over = false;
    if (expert_) {
      const ExpertAction action = expert_->Act(SimTime(now_ns));
      handle = action.handle;
      if (!action.arm_id.empty()) target = action.arm_id;
      if (!action.arm_id.empty() && action.arm_id != status_.selected_arm) {
        status_.selected_arm = action.arm_id;
      }
      status_.activity =
          runner_ ? absl::StrCat(runner_->Progress(), " | ", action.activity) : action.activity;
    } else {
      absl::StatusOr<HandleState> polled = source_->Poll(now_ns);
      if (polled.ok()) {
        handle = *polled;
        if (!device_ok) Notice("input device back: press the pedal again to correct");
        device_ok = true;
      } else if (absl::IsOutOfRange(polled.status())) {
        replay_over = true;
      } else {
        if (device_ok) {
          Notice(
              absl::StrCat("input device gone (", polled.status().message(), "): pedal released"));
          Log()->warn("input device gone: {}", std::string(polled.status().message()));
        }
        device_ok = false;
        if (now_ns >= next_reopen_ns) {
          (void)source_->Reopen();
          next_reopen_ns = now_ns + 1'000'000'000;
        }
      }
      if (replay_ && options_.arms.empty() && !source_->TargetArm().empty()) {
        target = source_->TargetArm();
      }
    }
    if (options_.watch_only) handle = HandleState();
    if (press_method_ != v1::CORRECTION_METHOD_UNSPECIFIED) handle.method = press_method_;
    status_.handle = handle;
    // An arm between episodes ignores the pedal (no policy target to correct): say so.
    const v1::ArmState* selected = SelectedArm();
    if (!handle.pedal) {
      idle_press_noticed_ = false;
    } else if (!idle_press_noticed_ && selected != nullptr &&
               selected->telemetry().episode_id().empty()) {
      idle_press_noticed_ = true;
      Notice(absl::StrCat("no episode is running on ", selected->arm_id(),
                          ": the pedal does nothing until one starts (S starts one)"));
    }

    SendParams params;
    if (expert_ || runner_) {
      params.method = options_.method;
      params.decay_rate = options_.plan.decay_rate;
    }
    if (recorder_ && origin_ns_ && now_ns >= *origin_ns_ && (tick || handle.pedal)) {
      RecordedSample sample;
      sample.t_s = (now_ns - *origin_ns_) * 1e-9;
      sample.arm_id = target;
      sample.handle = handle;
      if (absl::Status recorded = recorder_->Record(sample); !recorded.ok()) {
        Notice(std::string(recorded.message()));
      }
    }
    if (link_->up() && !options_.watch_only) {
      for (const v1::OperatorInput& input : encoder_.Encode(target, handle, params, now_ns, tick)) {
        if (link_->Send(input)) ++status_.inputs_sent;
      }
    }

    if (!status_.notice.empty() && now_ns > notice_until_ns_) status_.notice.clear();
    if (now_ns >= next_draw_ns) {
      ShowSelectedParameters();
      screen_->Draw(view_, status_);
      next_draw_ns = now_ns + 100'000'000;
    }

    if (runner_ && runner_->Done()) return FinishEpisodes();
    if (replay_over && !runner_) return Finish(0);
    if (timeout_s > 0.0 && (now_ns - start_ns_) * 1e-9 > timeout_s) {
      Finish(2);
      std::cerr << "error: DEADLINE_EXCEEDED: gave up after " << timeout_s << " s"
                << (runner_ ? absl::StrCat(" (", runner_->Progress(), ")") : "") << "\n";
      return 2;
    }
  }
  return Finish(runner_ ? 1 : 0);
}

bool Session::LockstepTickReady(const std::map<std::string, Awaited>& awaited) const {
  for (const auto& [arm_id, wait] : awaited) {
    const v1::ArmState* arm = nullptr;
    for (const v1::ArmState& state : view_.arms()) {
      if (state.arm_id() == arm_id) arm = &state;
    }
    if (arm == nullptr || !arm->connected()) continue;  // gone: nothing to wait for
    const v1::Telemetry& t = arm->telemetry();
    const bool moved = wait.starting ? (t.awaiting_input() && !t.episode_id().empty() &&
                                        t.episode_id() != wait.episode_id)
                                     : t.clock_step() > wait.clock_step;
    if (!moved) return false;
  }
  return true;
}

int Session::RunLockstep() {
  start_ns_ = WallNs();
  // A tick normally follows the last within milliseconds; this long without one is a fault.
  constexpr int64_t kStallNs = 60'000'000'000;
  constexpr int64_t kResendNs = 500'000'000;
  std::map<std::string, Awaited> awaited;
  std::map<std::string, v1::OperatorInput> answers;
  int64_t ticks = 0;
  int64_t last_tick_ns = start_ns_;
  int64_t last_resend_ns = start_ns_;
  int64_t next_draw_ns = 0;
  bool was_up = false;
  link_->Connect();
  SendParams params;
  params.method = options_.method;
  params.decay_rate = options_.plan.decay_rate;

  while (!g_stop) {
    std::optional<v1::ArmsView> view = link_->WaitView(std::chrono::milliseconds(50));
    const int64_t now_ns = WallNs();
    if (link_->TakeEnded() || (was_up && !link_->up() && !link_->connecting())) {
      const std::string why = link_->reason();
      if (absl::Status refused = PermanentRefusal(link_->code(), why); !refused.ok()) {
        Finish(1);
        std::cerr << "error: " << refused.message() << "\n";
        return 1;
      }
      Finish(1);
      std::cerr << "error: UNAVAILABLE: lost the server link in a lockstep session (" << why
                << "); the arms were released and answered by the server, so the run cannot "
                   "resume where it was\n";
      return 1;
    }
    if (link_->up()) was_up = true;
    status_.link_up = link_->up();
    if (view) {
      view_ = *view;
      have_view_ = true;
      CheckNamedArms(now_ns);
      if (!view->notice().empty() && view->notice() != last_server_notice_) {
        Notice(view->notice());
      }
      last_server_notice_ = view->notice();
    }
    if (!fatal_.ok()) {
      Finish(1);
      std::cerr << "error: " << client::DescribeError(fatal_) << "\n";
      return 1;
    }
    if (!status_.notice.empty() && now_ns > notice_until_ns_) status_.notice.clear();
    if (now_ns >= next_draw_ns) {
      ShowSelectedParameters();
      screen_->Draw(view_, status_);
      next_draw_ns = now_ns + 100'000'000;
    }
    if (options_.timeout_s > 0.0 && (now_ns - start_ns_) * 1e-9 > options_.timeout_s) {
      Finish(2);
      std::cerr << "error: DEADLINE_EXCEEDED: gave up after " << options_.timeout_s << " s\n";
      return 2;
    }
    if (now_ns - last_tick_ns > kStallNs) {
      Finish(2);
      std::cerr << "error: DEADLINE_EXCEEDED: no lockstep tick for 60 s"
                << (runner_ ? absl::StrCat(" (", runner_->Progress(), ")") : "") << "\n";
      return 2;
    }
    if (!have_view_ || !link_->up()) continue;
    // An arm still waiting on an answer it was sent (a lost message) gets it again.
    if (now_ns - last_resend_ns >= kResendNs) {
      last_resend_ns = now_ns;
      for (const v1::ArmState& arm : view_.arms()) {
        auto answer = answers.find(arm.arm_id());
        if (answer != answers.end() && arm.telemetry().awaiting_input() &&
            arm.telemetry().clock_step() == answer->second.answers_step()) {
          answer->second = encoder_.Resend(answer->second, now_ns);
          link_->Send(answer->second);
        }
      }
    }
    // With nothing to wait for, tick only on a new view (an idle session does not spin).
    if (!LockstepTickReady(awaited) || (awaited.empty() && !view)) continue;

    // One tick.
    ++ticks;
    last_tick_ns = now_ns;
    const double t_s = static_cast<double>(ticks) * options_.period_s;
    std::map<std::string, Awaited> next_awaited;
    if (runner_) {
      // Twice: the first pass ends episodes, the second starts the next ones on those arms.
      for (int pass = 0; pass < 2; ++pass) {
        for (const v1::CommandArmRequest& request : runner_->OnView(view_, now_ns)) {
          const absl::Status sent = client_->CommandArm(request);
          runner_->CommandResult(request.arm_id(), sent, now_ns);
          if (!sent.ok()) {
            Notice(absl::StrCat("starting an episode on ", request.arm_id(),
                                " failed: ", client::DescribeError(sent)));
            continue;
          }
          for (const v1::ArmState& arm : view_.arms()) {
            if (arm.arm_id() != request.arm_id()) continue;
            next_awaited[arm.arm_id()] =
                Awaited{arm.telemetry().clock_step(), arm.telemetry().episode_id(), true};
          }
        }
      }
      for (EndedEpisode& ended : runner_->TakeEnded()) {
        Log()->info("episode {} on {} ended (score {})", ended.episode_id, ended.arm_id,
                    ended.last_score);
        ended_.push_back(std::move(ended));
      }
      if (runner_->Done()) return FinishEpisodes();
    }
    expert_->See(t_s, view_);
    const ExpertAction action = expert_->Act(t_s);
    if (!action.arm_id.empty()) status_.selected_arm = action.arm_id;
    status_.handle = action.handle;
    status_.activity =
        runner_ ? absl::StrCat(runner_->Progress(), " | ", action.activity) : action.activity;
    for (const v1::ArmState& arm : view_.arms()) {
      const v1::Telemetry& t = arm.telemetry();
      if (!t.awaiting_input() || next_awaited.count(arm.arm_id()) > 0 ||
          std::find(options_.arms.begin(), options_.arms.end(), arm.arm_id()) ==
              options_.arms.end()) {
        continue;
      }
      auto answered = answers.find(arm.arm_id());
      if (answered != answers.end() && answered->second.answers_step() >= t.clock_step()) {
        continue;  // answered already (it has not moved on yet)
      }
      const HandleState handle = arm.arm_id() == action.arm_id ? action.handle : HandleState();
      v1::OperatorInput input =
          encoder_.Answer(arm.arm_id(), handle, params, t.clock_step(), now_ns);
      if (link_->Send(input)) ++status_.inputs_sent;
      answers[arm.arm_id()] = std::move(input);
      next_awaited[arm.arm_id()] = Awaited{t.clock_step(), t.episode_id(), false};
    }
    awaited = std::move(next_awaited);
  }
  return Finish(runner_ ? 1 : 0);
}

}  // namespace

absl::Status ValidateOperateOptions(const OperateOptions& o) {
  if (!(o.rate_hz >= 20.0 && o.rate_hz <= 1000.0)) {
    return absl::InvalidArgumentError(
        "--rate-hz must be in [20, 1000] (the arm drops input older than 100 ms)");
  }
  if (!(o.time_scale > 0.0)) return absl::InvalidArgumentError("--time-scale must be > 0");
  if (!(o.period_s > 0.0)) return absl::InvalidArgumentError("--period-s must be > 0");
  if (o.episodes < 0) return absl::InvalidArgumentError("--episodes must be >= 0");
  if (o.episodes > 0 && o.arms.empty() && !o.all_arms) {
    return absl::InvalidArgumentError("--episodes needs --arm ID (repeatable) or --arms all");
  }
  if (o.input == "sim-expert" && o.arms.empty() && !o.all_arms) {
    return absl::InvalidArgumentError("--input sim-expert needs --arm ID or --arms all");
  }
  if (o.clock != "wall" && o.clock != "lockstep") {
    return absl::InvalidArgumentError("--clock must be wall or lockstep");
  }
  if (o.clock == "lockstep" && (o.input != "sim-expert" || o.arms.empty())) {
    return absl::InvalidArgumentError(
        "--clock lockstep needs --input sim-expert and the arms named with --arm (the console "
        "answers each of their steps)");
  }
  if (o.clock == "lockstep" && !o.record_input.empty()) {
    // A recording is replayed on the wall clock; a lockstep session repeats exactly from its
    // seed and expert parameters instead.
    return absl::InvalidArgumentError(
        "--record-input records wall-clock sessions; a lockstep session repeats exactly from "
        "its --seed and --expert-* flags");
  }
  if (o.plan.decay_rate < 0.0 || o.plan.decay_rate >= 1.0) {
    return absl::InvalidArgumentError("--decay-rate must be in [0, 1)");
  }
  return o.expert.Validate();
}

int RunOperate(const OperateOptions& options) {
  if (absl::Status valid = ValidateOperateOptions(options); !valid.ok()) {
    std::cerr << "error: " << client::DescribeError(valid) << "\n";
    return 1;
  }
  absl::StatusOr<std::unique_ptr<client::ServerClient>> client =
      client::ServerClient::Create(options.connection);
  if (!client.ok()) {
    std::cerr << "error: " << client::DescribeError(client.status()) << "\n";
    return 1;
  }
  g_stop = false;
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  Session session(options, *std::move(client));
  return session.Run();
}

}  // namespace drc::console
