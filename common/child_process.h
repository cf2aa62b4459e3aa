#ifndef DRC_COMMON_CHILD_PROCESS_H_
#define DRC_COMMON_CHILD_PROCESS_H_

// A program that drc-experiment, a benchmark or a cross-process test starts: argv, where its
// output goes, and a promise that it is gone (SIGTERM, then SIGKILL) when the object is
// destroyed. The child gets its own process group and a SIGTERM if the thread that started it
// dies first, so no server, arm or console outlives the run that started it.

#include <sys/types.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace drc::common {

// Thread-safety: one owner; no method may race with another on the same object.
class ChildProcess {
 public:
  // Starts argv[0] (a path) with the arguments; stderr is appended to log_path and so is stdout,
  // unless stdout_path names a file of its own (truncated). INTERNAL when it cannot be started.
  static absl::StatusOr<ChildProcess> Start(const std::vector<std::string>& argv,
                                            const std::string& log_path,
                                            const std::string& stdout_path = "");
  // The same with stdout in a pipe that ReadStdoutUntil and WaitFor read; stderr is appended to
  // log_path, or is this process's own when log_path is empty.
  static absl::StatusOr<ChildProcess> StartCapturingStdout(const std::vector<std::string>& argv,
                                                           const std::string& log_path = "");
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();

  // Blocks until it exits; returns its exit code (128 + signal when killed).
  int Wait();
  // Its exit code if it exits within timeout_s, else nullopt (it keeps running). Captured
  // stdout is read meanwhile, so a child that writes more than a pipe holds cannot block.
  std::optional<int> WaitFor(double timeout_s);
  // True while it runs.
  bool Running();
  // SIGTERM to its process group; once the child has exited, or after grace_s, SIGKILL to what
  // is left of the group (nothing it started outlives it). Returns the child's exit code.
  int Stop(double grace_s = 5.0);
  // Sends `signal` (e.g. SIGKILL for a crash) and waits for the exit; returns the exit code.
  int Signal(int signal);

  // Captured stdout: reads what has arrived until done(everything so far) holds, the pipe
  // closes or timeout_s passes; returns everything read so far. Empty without capture.
  const std::string& ReadStdoutUntil(const std::function<bool(const std::string&)>& done,
                                     double timeout_s);
  const std::string& captured_stdout() const { return stdout_; }
  // Captured stdout: the HOST:PORT of the first "... listening on HOST:PORT" line (every drc
  // server prints one once bound), waiting up to timeout_s; "" if none came.
  std::string ReadListeningAddress(double timeout_s = 20.0);
  // The PORT of that address; 0 if none came.
  int ReadListeningPort(double timeout_s = 20.0);

  pid_t pid() const { return pid_; }
  const std::string& log_path() const { return log_path_; }
  const std::string& name() const { return name_; }

 private:
  ChildProcess(pid_t pid, std::string name, std::string log_path, int stdout_fd)
      : pid_(pid), name_(std::move(name)), log_path_(std::move(log_path)), stdout_fd_(stdout_fd) {}
  static absl::StatusOr<ChildProcess> Launch(const std::vector<std::string>& argv,
                                             const std::string& log_path,
                                             const std::string& stdout_path, bool capture);
  // Whether the child has exited, leaving it unreaped (a zombie keeps its pid and group id).
  bool ExitedUnreaped() const;
  // Reads what the pipe holds now, without blocking; false once it is closed.
  bool DrainStdout();
  void CloseStdout();

  pid_t pid_ = -1;
  std::string name_;
  std::string log_path_;
  int exit_code_ = -1;
  int stdout_fd_ = -1;
  std::string stdout_;
};

// Where another drc program is: beside this program's own executable (an installed layout),
// else in the build tree (<build>/<build_subdir>/<name> for a program in <build>/<dir>/), else
// on PATH. NOT_FOUND naming the places looked in.
absl::StatusOr<std::string> FindDrcProgram(const std::string& name,
                                           const std::string& build_subdir);

// Starts a drc server program (argv tells it to listen on 127.0.0.1:port) capturing its stdout,
// and waits up to timeout_s for its own "listening on HOST:PORT" line. UNAVAILABLE, the child
// stopped, when the line names another port or none comes (the program exited: e.g. the port,
// picked a moment before, was taken by another program meanwhile; its log says why). Something
// else answering on the port is not taken for the child: WaitForPort cannot tell them apart.
absl::StatusOr<ChildProcess> StartListening(const std::vector<std::string>& argv,
                                            const std::string& log_path, int port,
                                            double timeout_s);

// A TCP port on 127.0.0.1 that was free a moment ago (bound to port 0 and released).
absl::StatusOr<int> PickFreePort();

// Waits until something accepts connections on 127.0.0.1:port, up to timeout_s.
bool WaitForPort(int port, double timeout_s);

}  // namespace drc::common

#endif  // DRC_COMMON_CHILD_PROCESS_H_
