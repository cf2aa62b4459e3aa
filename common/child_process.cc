#include "common/child_process.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

#include "absl/strings/str_cat.h"

namespace drc::common {
namespace {

int ExitCode(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return -1;
}

}  // namespace

absl::StatusOr<ChildProcess> ChildProcess::Start(const std::vector<std::string>& argv,
                                                 const std::string& log_path,
                                                 const std::string& stdout_path) {
  return Launch(argv, log_path, stdout_path, /*capture=*/false);
}

absl::StatusOr<ChildProcess> ChildProcess::StartCapturingStdout(
    const std::vector<std::string>& argv, const std::string& log_path) {
  return Launch(argv, log_path, "", /*capture=*/true);
}

absl::StatusOr<ChildProcess> ChildProcess::Launch(const std::vector<std::string>& argv,
                                                  const std::string& log_path,
                                                  const std::string& stdout_path, bool capture) {
  if (argv.empty()) return absl::InvalidArgumentError("no program to start");
  std::vector<char*> args;
  for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  // The descriptors the child's stderr and stdout become (-1: keep this process's own).
  int log_fd = -1;
  if (!log_path.empty()) {
    log_fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log_fd < 0) {
      return absl::InternalError("cannot open log '" + log_path + "': " + std::strerror(errno));
    }
  }
  int out_fd = -1;
  int pipe_read_fd = -1;
  if (capture) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) {
      if (log_fd >= 0) ::close(log_fd);
      return absl::InternalError(std::string("pipe failed: ") + std::strerror(errno));
    }
    pipe_read_fd = fds[0];
    out_fd = fds[1];
  } else if (!stdout_path.empty()) {
    out_fd = ::open(stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  } else if (log_fd >= 0) {
    out_fd = ::dup(log_fd);
  }
  // -1 is only right when stdout stays this process's own (no file, no log, no capture).
  if (out_fd < 0 && (!stdout_path.empty() || log_fd >= 0)) {
    if (log_fd >= 0) ::close(log_fd);
    return absl::InternalError("cannot open '" + stdout_path + "': " + std::strerror(errno));
  }
  auto close_parent_copies = [&] {
    if (log_fd >= 0) ::close(log_fd);
    if (out_fd >= 0) ::close(out_fd);
  };
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    close_parent_copies();
    if (pipe_read_fd >= 0) ::close(pipe_read_fd);
    return absl::InternalError(std::string("fork failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // Child: its own process group, so a Ctrl-C of the parent reaches it only through us;
    // and a SIGTERM when the parent dies without stopping it (killed, crashed). (Children are
    // started from the main thread, whose exit is what PR_SET_PDEATHSIG watches.)
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(1);  // it died before the line above took effect
    if (out_fd >= 0) ::dup2(out_fd, STDOUT_FILENO);
    if (log_fd >= 0) ::dup2(log_fd, STDERR_FILENO);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    ::execv(args[0], args.data());
    std::fprintf(stderr, "exec %s failed: %s\n", args[0], std::strerror(errno));
    ::_exit(127);
  }
  close_parent_copies();
  if (pipe_read_fd >= 0) ::fcntl(pipe_read_fd, F_SETFL, O_NONBLOCK);
  const std::string name = argv[0].substr(argv[0].find_last_of('/') + 1);
  return ChildProcess(pid, name, log_path, pipe_read_fd);
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept
    : pid_(other.pid_),
      name_(std::move(other.name_)),
      log_path_(std::move(other.log_path_)),
      exit_code_(other.exit_code_),
      stdout_fd_(other.stdout_fd_),
      stdout_(std::move(other.stdout_)) {
  other.pid_ = -1;
  other.stdout_fd_ = -1;
}

ChildProcess& ChildProcess::operator=(ChildProcess&& other) noexcept {
  if (this != &other) {
    if (pid_ > 0) Stop();
    CloseStdout();
    pid_ = other.pid_;
    name_ = std::move(other.name_);
    log_path_ = std::move(other.log_path_);
    exit_code_ = other.exit_code_;
    stdout_fd_ = other.stdout_fd_;
    stdout_ = std::move(other.stdout_);
    other.pid_ = -1;
    other.stdout_fd_ = -1;
  }
  return *this;
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0) Stop();
  CloseStdout();
}

int ChildProcess::Wait() {
  if (pid_ <= 0) return exit_code_;
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  exit_code_ = ExitCode(status);
  pid_ = -1;
  return exit_code_;
}

bool ChildProcess::Running() {
  if (pid_ <= 0) return false;
  int status = 0;
  const pid_t done = ::waitpid(pid_, &status, WNOHANG);
  if (done == pid_) {
    exit_code_ = ExitCode(status);
    pid_ = -1;
    return false;
  }
  return true;
}

bool ChildProcess::ExitedUnreaped() const {
  siginfo_t info{};
  // WNOWAIT: the child stays a zombie, so its pid (the group's id) cannot be reused yet.
  return ::waitid(P_PID, pid_, &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid_;
}

int ChildProcess::Stop(double grace_s) {
  if (!Running()) return exit_code_;
  // The whole process group (the child made its own): a program run under a wrapper such as
  // heaptrack or a shell script is stopped with the wrapper.
  const pid_t group = pid_;
  ::kill(-group, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_s);
  while (std::chrono::steady_clock::now() < deadline && !ExitedUnreaped()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // Whatever of the group is left goes now: the child after its grace, and anything it started
  // that outlived it (a shell that traps TERM can lose the signal for a job it has just forked,
  // which then runs on). The child is not reaped before this, so the group id is still ours.
  ::kill(-group, SIGKILL);
  return Wait();
}

std::optional<int> ChildProcess::WaitFor(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    DrainStdout();
    if (!Running()) {
      DrainStdout();  // what it wrote just before it exited
      return exit_code_;
    }
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

int ChildProcess::Signal(int signal) {
  if (!Running()) return exit_code_;
  ::kill(pid_, signal);
  return Wait();
}

std::string ChildProcess::ReadListeningAddress(double timeout_s) {
  constexpr char kListening[] = "listening on ";
  const std::string& out = ReadStdoutUntil(
      [&](const std::string& text) {
        const size_t at = text.find(kListening);
        return at != std::string::npos && text.find('\n', at) != std::string::npos;
      },
      timeout_s);
  const size_t at = out.find(kListening);
  const size_t end = at == std::string::npos ? at : out.find('\n', at);
  if (end == std::string::npos) return "";
  const size_t start = at + sizeof(kListening) - 1;
  return out.substr(start, end - start);
}

int ChildProcess::ReadListeningPort(double timeout_s) {
  const std::string address = ReadListeningAddress(timeout_s);
  const size_t colon = address.rfind(':');
  return colon == std::string::npos ? 0 : std::atoi(address.c_str() + colon + 1);
}

const std::string& ChildProcess::ReadStdoutUntil(
    const std::function<bool(const std::string&)>& done, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (stdout_fd_ >= 0 && !done(stdout_)) {
    if (!DrainStdout() || done(stdout_)) break;
    if (std::chrono::steady_clock::now() >= deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return stdout_;
}

bool ChildProcess::DrainStdout() {
  if (stdout_fd_ < 0) return false;
  char buffer[4096];
  while (true) {
    const ssize_t n = ::read(stdout_fd_, buffer, sizeof(buffer));
    if (n > 0) {
      stdout_.append(buffer, static_cast<size_t>(n));
    } else if (n == 0) {
      CloseStdout();  // the child closed it (exited)
      return false;
    } else {
      return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
    }
  }
}

void ChildProcess::CloseStdout() {
  if (stdout_fd_ >= 0) ::close(stdout_fd_);
  stdout_fd_ = -1;
}

absl::StatusOr<std::string> FindDrcProgram(const std::string& name,
                                           const std::string& build_subdir) {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (!error) {
    candidates.push_back(self.parent_path() / name);
    candidates.push_back(self.parent_path().parent_path() / build_subdir / name);
  }
  if (const char* path = std::getenv("PATH")) {
    std::string dirs = path;
    for (size_t start = 0; start <= dirs.size();) {
      const size_t end = std::min(dirs.find(':', start), dirs.size());
      if (end > start) candidates.push_back(fs::path(dirs.substr(start, end - start)) / name);
      start = end + 1;
    }
  }
  std::string looked;
  for (const fs::path& candidate : candidates) {
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
    if (looked.size() < 400) looked += (looked.empty() ? "" : ", ") + candidate.string();
  }
  return absl::NotFoundError(
      absl::StrCat(name, " not found (looked in ", looked, "); build it or put it on PATH"));
}

absl::StatusOr<int> PickFreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return absl::InternalError("socket failed");
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof(address);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    ::close(fd);
    return absl::InternalError("cannot bind a port on 127.0.0.1");
  }
  const int port = ntohs(address.sin_port);
  ::close(fd);
  return port;
}

absl::StatusOr<ChildProcess> StartListening(const std::vector<std::string>& argv,
                                            const std::string& log_path, int port,
                                            double timeout_s) {
  absl::StatusOr<ChildProcess> child = ChildProcess::StartCapturingStdout(argv, log_path);
  if (!child.ok()) return child.status();
  const std::string address = child->ReadListeningAddress(timeout_s);
  const std::string expected = ":" + std::to_string(port);
  if (address.size() > expected.size() &&
      address.compare(address.size() - expected.size(), expected.size(), expected) == 0) {
    return child;
  }
  child->Stop();
  return absl::UnavailableError(
      absl::StrCat(child->name(), " did not listen on port ", port,
                   address.empty() ? absl::StrCat(" (no \"listening on\" line within ", timeout_s,
                                                  " s; another program may hold the port)")
                                   : " (it listens on " + address + ")",
                   log_path.empty() ? "" : "; see " + log_path));
}

bool WaitForPort(int port, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    address.sin_port = htons(static_cast<uint16_t>(port));
    const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0;
    ::close(fd);
    if (ok) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

}  // namespace drc::common
