#ifndef DRC_EXPERIMENT_CHILD_PROCESS_H_
#define DRC_EXPERIMENT_CHILD_PROCESS_H_

// A program the experiment starts: argv, a log file for its stdout and stderr, and a promise
// that it is gone (SIGTERM, then SIGKILL) when the object is destroyed.

#include <sys/types.h>

#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace drc::experiment {

// Thread-safety: one owner; Wait and Stop must not race on the same object.
class ChildProcess {
 public:
  // Starts argv[0] (a path) with the arguments; stderr goes to log_path and so does stdout,
  // unless stdout_path names a file of its own. INTERNAL when it cannot be started.
  static absl::StatusOr<ChildProcess> Start(const std::vector<std::string>& argv,
                                            const std::string& log_path,
                                            const std::string& stdout_path = "");
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();

  // Blocks until it exits; returns its exit code (128 + signal when killed).
  int Wait();
  // True while it runs.
  bool Running();
  // SIGTERM, then SIGKILL after grace_s; returns the exit code.
  int Stop(double grace_s = 5.0);

  pid_t pid() const { return pid_; }
  const std::string& log_path() const { return log_path_; }
  const std::string& name() const { return name_; }

 private:
  ChildProcess(pid_t pid, std::string name, std::string log_path)
      : pid_(pid), name_(std::move(name)), log_path_(std::move(log_path)) {}

  pid_t pid_ = -1;
  std::string name_;
  std::string log_path_;
  int exit_code_ = -1;
};

// A TCP port on 127.0.0.1 that was free a moment ago (bound to port 0 and released).
absl::StatusOr<int> PickFreePort();

// Waits until something accepts connections on 127.0.0.1:port, up to timeout_s.
bool WaitForPort(int port, double timeout_s);

}  // namespace drc::experiment

#endif  // DRC_EXPERIMENT_CHILD_PROCESS_H_
