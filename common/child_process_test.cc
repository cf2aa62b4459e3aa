#include "common/child_process.h"

#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "gtest/gtest.h"

namespace drc::common {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("drc_child_process_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

TEST(ChildProcessTest, CapturedStdoutIsReadAndTheExitCodeReturned) {
  absl::StatusOr<ChildProcess> child =
      ChildProcess::StartCapturingStdout({"/bin/sh", "-c", "echo listening on 1.2.3.4:5; exit 3"});
  ASSERT_TRUE(child.ok()) << child.status();
  const std::string& out = child->ReadStdoutUntil(
      [](const std::string& text) { return text.find('\n') != std::string::npos; }, 10.0);
  EXPECT_EQ(out, "listening on 1.2.3.4:5\n");
  EXPECT_EQ(child->ReadListeningAddress(1.0), "1.2.3.4:5");
  EXPECT_EQ(child->ReadListeningPort(1.0), 5);
  EXPECT_EQ(child->WaitFor(10.0), 3);
  EXPECT_FALSE(child->Running());
}

TEST(ChildProcessTest, StderrAndStdoutGoToTheLogUnlessStdoutHasAFile) {
  const std::string log = TempPath("log");
  const std::string out = TempPath("out");
  {
    absl::StatusOr<ChildProcess> both =
        ChildProcess::Start({"/bin/sh", "-c", "echo to-out; echo to-err >&2"}, log);
    ASSERT_TRUE(both.ok()) << both.status();
    EXPECT_EQ(both->Wait(), 0);
    absl::StatusOr<ChildProcess> split =
        ChildProcess::Start({"/bin/sh", "-c", "echo own-out; echo own-err >&2"}, log, out);
    ASSERT_TRUE(split.ok()) << split.status();
    EXPECT_EQ(split->Wait(), 0);
  }
  EXPECT_EQ(Slurp(log), "to-out\nto-err\nown-err\n");
  EXPECT_EQ(Slurp(out), "own-out\n");
  std::filesystem::remove(log);
  std::filesystem::remove(out);
}

TEST(ChildProcessTest, WaitForTimesOutOnARunningChildAndSignalEndsIt) {
  absl::StatusOr<ChildProcess> child = ChildProcess::StartCapturingStdout({"/bin/sleep", "30"});
  ASSERT_TRUE(child.ok()) << child.status();
  EXPECT_EQ(child->WaitFor(0.1), std::nullopt);
  EXPECT_TRUE(child->Running());
  EXPECT_EQ(child->Signal(SIGKILL), 128 + SIGKILL);
  EXPECT_FALSE(child->Running());
}

TEST(ChildProcessTest, AProgramThatCannotRunExitsWith127AndSaysWhy) {
  const std::string log = TempPath("missing");
  {
    absl::StatusOr<ChildProcess> child = ChildProcess::Start({"/nonexistent/program"}, log);
    ASSERT_TRUE(child.ok()) << child.status();
    EXPECT_EQ(child->Wait(), 127);
  }
  EXPECT_NE(Slurp(log).find("exec /nonexistent/program failed"), std::string::npos);
  std::filesystem::remove(log);
  EXPECT_FALSE(ChildProcess::Start({}, log).ok());
  EXPECT_FALSE(ChildProcess::Start({"/bin/true"}, "/nonexistent/dir/log").ok());
}

TEST(ChildProcessTest, DestroyingItStopsTheChild) {
  pid_t pid = -1;
  {
    absl::StatusOr<ChildProcess> child = ChildProcess::Start({"/bin/sleep", "30"}, "/dev/null");
    ASSERT_TRUE(child.ok()) << child.status();
    pid = child->pid();
    ChildProcess moved = std::move(*child);  // the moved-from object must not stop it
    EXPECT_EQ(::kill(pid, 0), 0);
  }
  EXPECT_NE(::kill(pid, 0), 0);  // reaped: no such process
}

// A program run under a wrapper (heaptrack, a shell script) is stopped with it: Stop signals
// the child's whole process group, not only the wrapper.
TEST(ChildProcessTest, StopEndsWhatTheChildStarted) {
  const std::string pid_file = TempPath("grandchild.pid");
  std::filesystem::remove(pid_file);
  absl::StatusOr<ChildProcess> child = ChildProcess::StartCapturingStdout(
      {"/bin/sh", "-c",
       "trap 'exit 0' TERM; /bin/sleep 30 & echo $! > " + pid_file + "; echo started; wait"});
  ASSERT_TRUE(child.ok()) << child.status();
  child->ReadStdoutUntil(
      [](const std::string& out) { return out.find("started") != std::string::npos; }, 10.0);
  const pid_t grandchild = std::atoi(Slurp(pid_file).c_str());
  ASSERT_GT(grandchild, 0);
  EXPECT_EQ(::kill(grandchild, 0), 0);
  child->Stop();
  bool gone = false;
  for (int i = 0; i < 250 && !gone; ++i) {
    // Dead: no such process, or a zombie not yet reaped by whoever adopted it.
    const std::string stat = Slurp("/proc/" + std::to_string(grandchild) + "/stat");
    const size_t paren = stat.rfind(')');
    gone = ::kill(grandchild, 0) != 0 ||
           (paren != std::string::npos && paren + 2 < stat.size() && stat[paren + 2] == 'Z');
    if (!gone) ::usleep(20'000);
  }
  EXPECT_TRUE(gone) << "the wrapper's child " << grandchild << " outlived Stop()";
  if (!gone) ::kill(grandchild, SIGKILL);
  std::filesystem::remove(pid_file);
}

// A server told to listen on a port counts as started only on its own word: a program that
// says another port, or that exits without a word (its port taken), is refused and stopped.
TEST(ChildProcessTest, StartListeningTakesOnlyTheProgramsOwnLineForItsPort) {
  absl::StatusOr<ChildProcess> right = StartListening(
      {"/bin/sh", "-c", "echo drc-x listening on 127.0.0.1:4711; exec sleep 30"}, "", 4711, 10.0);
  ASSERT_TRUE(right.ok()) << right.status();
  EXPECT_TRUE(right->Running());

  absl::StatusOr<ChildProcess> other = StartListening(
      {"/bin/sh", "-c", "echo drc-x listening on 127.0.0.1:47110; exec sleep 30"}, "", 4711, 10.0);
  ASSERT_FALSE(other.ok());
  EXPECT_EQ(other.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(other.status().message().find("127.0.0.1:47110"), std::string::npos) << other.status();

  const std::string log = TempPath("taken.log");
  absl::StatusOr<ChildProcess> taken = StartListening(
      {"/bin/sh", "-c", "echo cannot listen on 127.0.0.1:4711 >&2; exit 1"}, log, 4711, 10.0);
  ASSERT_FALSE(taken.ok());
  EXPECT_EQ(taken.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(taken.status().message().find("another program"), std::string::npos) << taken.status();
  EXPECT_NE(taken.status().message().find(log), std::string::npos) << taken.status();
  std::filesystem::remove(log);
}

}  // namespace
}  // namespace drc::common
