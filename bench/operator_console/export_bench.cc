// export_bench: `drc-console episodes export` as a user runs it. Fills a store with synthetic
// ended episodes (600 steps each, 20 features; with images two 320 x 240 JPEG frames per step,
// the simulated arm's cameras), starts the real drc-server on it and times the real
// drc-console writing the robomimic file. Prints steps/s and the console's peak RSS (VmHWM,
// polled every 10 ms) for a small and a large export, so memory that grows with the number of
// episodes shows as a difference between the two.
//
//   export_bench [--steps 100000] [--small-steps 20000] [--image-steps 3000]
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/child_process.h"
#include "storage/store.h"

namespace {

namespace fs = std::filesystem;
using drc::common::ChildProcess;

constexpr int kEpisodeSteps = 600;
constexpr int kFeatures = 20;
constexpr char kToken[] = "bench-token";

// A frame like the simulated cameras': a shaded table, a few objects, sensor noise.
std::string Jpeg(int seed) {
  cv::Mat image(240, 320, CV_8UC3);
  for (int y = 0; y < image.rows; ++y) {
    image.row(y).setTo(cv::Scalar(90 + y / 4, 110 + y / 5, 120 + y / 6));
  }
  cv::rectangle(image, cv::Rect(40 + 10 * seed, 150, 120, 60), cv::Scalar(60, 60, 200), -1);
  cv::circle(image, cv::Point(220, 90 + 5 * seed), 18, cv::Scalar(40, 40, 220), -1);
  cv::circle(image, cv::Point(250, 120), 10, cv::Scalar(40, 160, 60), -1);
  cv::Mat noise(image.size(), CV_8UC3);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(3));
  image += noise;
  std::vector<uint8_t> bytes;
  cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, 80});
  return std::string(bytes.begin(), bytes.end());
}

// A store of `steps` steps in ended episodes of kEpisodeSteps.
bool FillStore(const std::string& path, int steps, bool images) {
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path + suffix);
  drc::storage::StoreOptions options;
  options.path = path;
  options.synchronous_full = false;
  auto store = drc::storage::Store::Open(options);
  if (!store.ok()) {
    std::fprintf(stderr, "%s\n", store.status().ToString().c_str());
    return false;
  }
  const std::string top = Jpeg(0), wrist = Jpeg(1);
  (*store)->Begin().IgnoreError();
  for (int first = 0, e = 0; first < steps; first += kEpisodeSteps, ++e) {
    const std::string id = "bench-" + std::to_string(e);
    drc::storage::EpisodeStartRow start;
    start.episode_id = id;
    start.arm_id = "bench-arm";
    start.task = "harvest";
    start.method = 1;
    start.dataset_tag = 2;
    start.start_ns = 1'000'000'000LL * e;
    (*store)->StartEpisode(start).IgnoreError();
    const int n = std::min(kEpisodeSteps, steps - first);
    std::vector<drc::storage::StepRow> rows(n);
    for (int i = 0; i < n; ++i) {
      drc::storage::StepRow& r = rows[i];
      r.episode_id = id;
      r.step_index = i;
      r.stamp_ns = start.start_ns + 100'000'000LL * i;
      r.image_features.assign(kFeatures, 0.01f * (i % 100));
      r.gripper_pose = {.x_m = 0.4, .y_m = 0.001 * i, .z_m = 0.3, .qw = 1.0};
      r.policy_action.pose = r.gripper_pose;
      r.executed_action.pose = r.gripper_pose;
      r.pedal_held = i % 7 == 0;
      r.method = 1;
      r.decay_factor = r.pedal_held ? 1.0 : 0.5;
      r.policy_version = "v1";
      if (images) {
        r.frames = {{.camera = "top", .width_px = 320, .height_px = 240, .jpeg = top},
                    {.camera = "wrist", .width_px = 320, .height_px = 240, .jpeg = wrist}};
      }
    }
    (*store)->InsertSteps(rows);
    drc::storage::EpisodeEndRow end;
    end.episode_id = id;
    end.score = 1.0;
    end.outcome = "success";
    end.end_ns = start.start_ns + 60'000'000'000LL;
    (*store)->EndEpisode(end, "bench-arm").IgnoreError();
  }
  return (*store)->Commit().ok();
}

double VmHwmMiB(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0.0;
}

// User + system CPU seconds a process has used so far (/proc/PID/stat).
double CpuSeconds(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const size_t close = text.rfind(')');
  if (close == std::string::npos) return 0.0;
  std::istringstream fields(text.substr(close + 2));
  std::string field;
  double ticks = 0.0;
  for (int i = 3; i <= 15 && fields >> field; ++i) {
    if (i == 14 || i == 15) ticks += std::stod(field);  // utime, stime
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

struct Result {
  bool ok = false;
  nlohmann::json summary;
  double peak_rss_mib = 0.0;
  double console_cpu_s = 0.0;
};

Result Export(const std::string& console, const std::string& address, const std::string& out,
              bool images, const fs::path& dir) {
  std::vector<std::string> argv = {console,  "--server", address,  "--token", kToken,
                                   "--json", "episodes", "export", "--out",   out};
  if (images) argv.push_back("--images");
  absl::StatusOr<ChildProcess> child =
      ChildProcess::StartCapturingStdout(argv, (dir / "console.log").string());
  Result result;
  if (!child.ok()) return result;
  std::optional<int> code;
  while (!(code = child->WaitFor(0.01))) {
    result.peak_rss_mib = std::max(result.peak_rss_mib, VmHwmMiB(child->pid()));
    result.console_cpu_s = std::max(result.console_cpu_s, CpuSeconds(child->pid()));
  }
  result.ok = *code == 0;
  if (result.ok) result.summary = nlohmann::json::parse(child->captured_stdout(), nullptr, false);
  return result;
}

}  // namespace

int main(int argc, char** argv) {
  int steps = 100'000, small_steps = 20'000, image_steps = 3'000;
  std::string server = DRC_SERVER_BINARY, console = DRC_CONSOLE_BINARY;
  std::string dir_flag = (fs::temp_directory_path() / "drc_export_bench").string();
  CLI::App app{"export_bench: drc-console episodes export throughput and memory"};
  app.add_option("--steps", steps)->capture_default_str();
  app.add_option("--small-steps", small_steps)->capture_default_str();
  app.add_option("--image-steps", image_steps)->capture_default_str();
  app.add_option("--dir", dir_flag)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const fs::path dir = dir_flag;
  fs::create_directories(dir);
  std::ofstream(dir / "tokens") << "viewer " << kToken << " bench\n";

  struct Case {
    int steps;
    bool images;
  };
  for (const Case c : {Case{small_steps, false}, Case{steps, false}, Case{image_steps, true}}) {
    const std::string db = (dir / "drc.sqlite").string();
    if (!FillStore(db, c.steps, c.images)) return 1;
    absl::StatusOr<ChildProcess> hub = ChildProcess::StartCapturingStdout(
        {server, "--listen", "127.0.0.1:0", "--db", db, "--tokens", (dir / "tokens").string(),
         "--retrain-every", "0"},
        (dir / "server.log").string());
    if (!hub.ok()) return 1;
    const std::string address = "127.0.0.1:" + std::to_string(hub->ReadListeningPort(20.0));
    const std::string out = (dir / "export.hdf5").string();
    const double server_cpu_before = CpuSeconds(hub->pid());
    const Result r = Export(console, address, out, c.images, dir);
    const double server_cpu_s = CpuSeconds(hub->pid()) - server_cpu_before;
    if (!r.ok || r.summary.is_discarded()) {
      std::fprintf(stderr, "export failed; see %s\n", (dir / "console.log").c_str());
      return 1;
    }
    std::printf(
        "export %7d steps (%4lld episodes)%s: %.2f s, %8.0f steps/s, %7.1f MB written, console "
        "peak RSS %.1f MiB; CPU console %.2f s, server %.2f s\n",
        c.steps, static_cast<long long>(r.summary["episodes"].get<int64_t>()),
        c.images ? " with 2 x 320x240 images" : "                        ",
        r.summary["seconds"].get<double>(), r.summary["steps_per_s"].get<double>(),
        r.summary["bytes"].get<int64_t>() / 1e6, r.peak_rss_mib, r.console_cpu_s, server_cpu_s);
    fs::remove(out);
  }
  fs::remove_all(dir);
  return 0;
}
