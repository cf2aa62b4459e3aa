#include "arm_agent/arm_app.h"

#include <spdlog/spdlog.h>

#include <csignal>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <regex>

#include "arm_agent/perception/features.h"
#include "arm_agent/sim/camera_model.h"
#include "arm_agent/sim/scripted_policy.h"
#include "arm_agent/sim/sim_backend.h"
#include "arm_agent/sim/sim_params.h"
#include "arm_agent/video/episode_recorder.h"
#include "common/file.h"
#include "policy_service/learned_policy.h"
#include "proto/address.h"
#include "proto/tls.h"

namespace drc::arm {
namespace {

ArmAgent* g_agent = nullptr;

void OnSignal(int) {
  if (g_agent != nullptr) g_agent->RequestStop();
}

absl::StatusOr<drc::v1::DatasetTag> ParseDatasetTag(const std::string& name) {
  if (name == "demo") return drc::v1::DATASET_TAG_DEMO;
  if (name == "corrected") return drc::v1::DATASET_TAG_CORRECTED;
  if (name == "evaluation") return drc::v1::DATASET_TAG_EVALUATION;
  return absl::InvalidArgumentError("--dataset-tag must be demo, corrected or evaluation, not '" +
                                    name + "'");
}

absl::StatusOr<core::CorrectionMethod> ParseMethod(const std::string& name) {
  if (name == "drc") return core::CorrectionMethod::kDrc;
  if (name == "absolute") return core::CorrectionMethod::kAbsolute;
  if (name == "teleop") return core::CorrectionMethod::kTeleop;
  return absl::InvalidArgumentError("--method must be drc, absolute or teleop, not '" + name + "'");
}

policy::ExpectedSpec ArmSpec(const core::ControllerConfig& controller) {
  policy::ExpectedSpec spec;
  spec.image_feature_count = perception::kFeatureCount;
  spec.prediction_horizon = controller.chunk.prediction_horizon;
  spec.action_dim = 7;
  return spec;
}

// --record-video: one .avi per episode, written by the recorder thread.
class VideoSink : public EpisodeVideoSink {
 public:
  VideoSink(std::string dir, double fps, video::TopProjector projector)
      : dir_(std::move(dir)), fps_(fps), projector_(std::move(projector)) {}

  void Begin(const std::string& episode_id) override {
    absl::StatusOr<std::unique_ptr<video::EpisodeRecorder>> recorder =
        video::EpisodeRecorder::Open(dir_, episode_id, fps_, projector_);
    if (!recorder.ok()) {
      spdlog::error("--record-video: {}", recorder.status().ToString());
      return;
    }
    recorder_ = std::move(*recorder);
  }

  void Frame(const CameraImages& images, const core::ControlStep& step, const BackendState& state,
             const std::optional<TaskStatus>& task) override {
    if (!recorder_) return;
    video::FrameOverlay overlay;
    overlay.step = step.step;
    overlay.mode =
        step.pedal_held ? core::CorrectionMethodName(step.method) : core::ArmModeName(step.mode);
    if (task) {
      overlay.phase = task->phase;
      if (task->done) overlay.score = task->score;
    }
    if (step.policy_action_valid) overlay.policy_action = step.policy_action;
    overlay.executed_action = step.executed;
    overlay.correction = step.offset;
    overlay.measured_pose = state.measured_pose;
    if (absl::Status status = recorder_->AddFrame(images, overlay); !status.ok()) {
      spdlog::warn("--record-video: {}", status.ToString());
    }
  }

  void End() override {
    if (!recorder_) return;
    if (absl::Status status = recorder_->Close(); !status.ok()) {
      spdlog::warn("--record-video: {}", status.ToString());
    } else {
      spdlog::info("video: {} ({} frames)", recorder_->path(), recorder_->frames());
    }
    recorder_.reset();
  }

 private:
  std::string dir_;
  double fps_;
  video::TopProjector projector_;
  std::unique_ptr<video::EpisodeRecorder> recorder_;
};

}  // namespace

absl::Status ValidateOptions(const ArmOptions& options) {
  static const std::regex kId("[A-Za-z0-9_.-]{1,64}");
  if (!std::regex_match(options.agent.arm_id, kId)) {
    return absl::InvalidArgumentError("--arm-id must be 1-64 characters of [A-Za-z0-9_.-]");
  }
  if (options.link.server_address.empty())
    return absl::InvalidArgumentError("--server is required");
  if (absl::Status s = address::CheckHostPort(options.link.server_address, address::Use::kDial);
      !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("--server: ", s.message()));
  }
  if (absl::Status s = tls::ClientCredentials({.ca = options.link.tls_ca_file,
                                               .cert = options.link.tls_cert_file,
                                               .key = options.link.tls_key_file})
                           .status();
      !s.ok()) {
    return s;
  }
  if (options.backend != "sim") {
    return absl::InvalidArgumentError("--backend '" + options.backend +
                                      "' is not built in; see docs/backends.md to add one");
  }
  if (!(options.sim_settle_scale >= 0.0 && options.sim_settle_scale <= 5.0)) {
    return absl::InvalidArgumentError("--sim-settle-scale must be in [0, 5]");
  }
  if (!sim::ParseTask(options.agent.task).ok()) {
    return absl::InvalidArgumentError("--task must be harvest or wipe");
  }
  // The object is checked here, before the arm connects, not at its first episode.
  const std::string& object = options.agent.object;
  if (*sim::ParseTask(options.agent.task) == sim::Task::kHarvest) {
    if (!object.empty() && !sim::FindFruit(object).ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("--object '", object,
                       "' is not a harvest object (raspberry, orange_tomato, green_tomato)"));
    }
  } else if (!object.empty() && object != "stain") {
    return absl::InvalidArgumentError(
        absl::StrCat("--object '", object, "' is not a wipe object (stain)"));
  }
  if (!(options.agent.time_scale > 0.0 && options.agent.time_scale <= 1000.0)) {
    return absl::InvalidArgumentError("--time-scale must be in (0, 1000]");
  }
  if (!(options.agent.telemetry_hz > 0.0 && options.agent.telemetry_hz <= 1000.0)) {
    return absl::InvalidArgumentError("--telemetry-hz must be in (0, 1000]");
  }
  if (options.agent.episodes < 0) return absl::InvalidArgumentError("--episodes must be >= 0");
  if (absl::Status status = ParseMethod(options.method).status(); !status.ok()) return status;
  if (absl::Status status = ParseDatasetTag(options.dataset_tag).status(); !status.ok()) {
    return status;
  }
  return options.agent.controller.Validate();
}

namespace {

std::string SpoolPath(const ArmOptions& options) {
  return options.spool_path.empty() ? "drc-arm-" + options.agent.arm_id + ".spool"
                                    : options.spool_path;
}

}  // namespace

int ListQuarantine(const std::string& spool_path, std::ostream& out, std::ostream& err) {
  // Listing must not leave an empty spool behind where there was none.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(spool_path, ec)) {
    err << "drc-arm: no spool at '" << spool_path << "'\n";
    return 1;
  }
  absl::StatusOr<std::unique_ptr<Spool>> spool = Spool::Open(spool_path);
  absl::StatusOr<std::vector<QuarantinedItem>> items =
      spool.ok() ? (*spool)->Quarantined() : spool.status();
  if (!items.ok()) {
    err << "drc-arm: " << items.status().message() << "\n";
    return 1;
  }
  for (const QuarantinedItem& item : *items) {
    const std::time_t seconds = static_cast<std::time_t>(item.quarantined_unix_ns / 1000000000);
    std::tm utc{};
    gmtime_r(&seconds, &utc);
    char when[32];
    std::strftime(when, sizeof(when), "%Y-%m-%dT%H:%M:%SZ", &utc);
    out << item.episode_id << '\t';
    switch (item.kind) {
      case QuarantinedItem::Kind::kStep:
        out << item.step_index;
        break;
      case QuarantinedItem::Kind::kEpisodeStart:
        out << "start";
        break;
      case QuarantinedItem::Kind::kEpisodeEnd:
        out << "end";
        break;
    }
    out << '\t' << when << '\t' << item.reason << '\n';
  }
  err << "drc-arm: " << items->size() << " quarantined item(s) in " << spool_path << "\n";
  return 0;
}

int RunArm(const ArmOptions& options_in) {
  ArmOptions options = options_in;
  spdlog::set_level(spdlog::level::from_str(options.log_level));
  if (options.list_quarantine) {
    if (options.spool_path.empty() && options.agent.arm_id.empty()) {
      spdlog::error("--list-quarantine needs --spool PATH (or --arm-id, for the default spool)");
      return 2;
    }
    return ListQuarantine(SpoolPath(options), std::cout, std::cerr);
  }
  if (absl::Status status = ValidateOptions(options); !status.ok()) {
    spdlog::error("{}", std::string(status.message()));
    return 2;
  }
  options.agent.controller.initial_params.method = *ParseMethod(options.method);
  options.agent.dataset_tag = *ParseDatasetTag(options.dataset_tag);

  sim::SimBackendConfig sim_config;
  sim_config.task = *sim::ParseTask(options.agent.task);
  sim_config.params.arm.rail_settle_max_m *= options.sim_settle_scale;
  if (options.agent.object.empty()) {
    options.agent.object = sim_config.task == sim::Task::kHarvest ? "raspberry" : "stain";
  }
  auto backend = std::make_unique<sim::SimBackend>(sim_config);
  if (!options_in.workspace_overridden) {
    // The sim's reachable box: the rope (y 0.30 m) and whiteboard (y 0.32 m) in front, the
    // collection box and the hanging area (x within ±0.25 m) at z 0.15-0.50 m, with margin for
    // the approach; nothing outside it is part of either task.
    options.agent.controller.limits.workspace_min_m = Eigen::Vector3d(-0.40, -0.10, 0.05);
    options.agent.controller.limits.workspace_max_m = Eigen::Vector3d(0.40, 0.40, 0.60);
  }

  std::shared_ptr<const policy::Policy> initial;
  if (options.policy == "scripted") {
    sim::ScriptedPolicyConfig scripted;
    scripted.task = sim_config.task;
    scripted.layout = sim_config.params;
    scripted.period_s = options.agent.controller.period_s;
    scripted.prediction_horizon = options.agent.controller.chunk.prediction_horizon;
    initial = std::make_shared<sim::ScriptedPolicy>(scripted);
    spdlog::warn("running the sim-only scripted controller: a baseline, not a learned policy");
  } else if (options.policy != "none") {
    absl::StatusOr<std::string> bytes =
        common::ReadFileContents(options.policy, "the policy artifact");
    absl::StatusOr<std::unique_ptr<policy::Policy>> loaded =
        bytes.ok() ? policy::LoadPolicy(*bytes, ArmSpec(options.agent.controller))
                   : absl::StatusOr<std::unique_ptr<policy::Policy>>(bytes.status());
    if (!loaded.ok()) {
      spdlog::error("--policy {}: {}", options.policy, std::string(loaded.status().message()));
      return 2;
    }
    initial = std::move(*loaded);
  }

  const std::string spool_path = SpoolPath(options);
  absl::StatusOr<std::unique_ptr<Spool>> spool = Spool::Open(spool_path);
  if (!spool.ok()) {
    spdlog::error("{}", std::string(spool.status().message()));
    return 1;
  }
  if (absl::StatusOr<int64_t> quarantined = (*spool)->QuarantinedItems();
      quarantined.ok() && *quarantined > 0) {
    spdlog::warn(
        "the spool holds {} step(s) or episode event(s) the server rejected for good; drc-arm "
        "--list-quarantine "
        "--spool {} lists them",
        *quarantined, spool_path);
  }

  perception::PerceptionConfig perception_config;
  perception_config.mirrors = sim::SimMirrors();
  ObservationBuilder build = [perception_config](const CameraImages& images,
                                                 const BackendState& state) {
    return perception::BuildObservation(images, state, perception_config);
  };
  const policy::ExpectedSpec spec = ArmSpec(options.agent.controller);
  PolicyLoader loader = [spec](const std::string& bytes) {
    return policy::LoadPolicy(bytes, spec);
  };

  std::unique_ptr<EpisodeVideoSink> video_sink;
  if (!options.record_video_dir.empty()) {
    const sim::PinholeCamera top = sim::TopCamera();
    video_sink = std::make_unique<VideoSink>(
        options.record_video_dir, 1.0 / options.agent.controller.period_s,
        [top](const Eigen::Vector3d& point) -> std::optional<cv::Point2d> {
          std::optional<Eigen::Vector2d> pixel = top.ProjectWorld(point);
          if (!pixel) return std::nullopt;
          return cv::Point2d(pixel->x(), pixel->y());
        });
  }
  ArmAgent agent(options.agent, std::move(backend), std::move(build), std::move(initial),
                 std::move(loader), std::move(*spool), options.link, std::move(video_sink));
  g_agent = &agent;
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  absl::StatusOr<AgentSummary> summary = agent.Run();
  g_agent = nullptr;
  if (!summary.ok()) {
    spdlog::error("{}", summary.status().ToString());
    return 1;
  }
  spdlog::info("{} episodes, {} steps{}", summary->episodes_finished, summary->steps,
               options.agent.episodes > 0
                   ? (summary->drained ? ", all uploaded" : ", NOT all uploaded (spool kept)")
                   : "");
  return options.agent.episodes > 0 && !summary->drained ? 3 : 0;
}

}  // namespace drc::arm
