#include "policy_service/trainer_service.h"

#include <grpcpp/grpcpp.h>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <thread>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/cleanup/cleanup.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "common/log.h"
#include "common/sha256.h"
#include "core/status_macros.h"
#include "policy_service/artifact.h"
#include "proto/address.h"
#include "proto/convert.h"
#include "spdlog/spdlog.h"

namespace drc::policy {
namespace {

std::shared_ptr<spdlog::logger> Logger() { return common::ComponentLogger("policy"); }

constexpr double kMaxQuaternionNormError = 1e-3;
constexpr auto kCancelPollPeriod = std::chrono::milliseconds(10);
constexpr auto kProgressPeriod = std::chrono::milliseconds(200);

grpc::Status ToGrpc(const absl::Status& status) {
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()), std::string(status.message()));
}

// `status` with `what` in front of its message.
absl::Status WithContext(const absl::Status& status, const std::string& what) {
  return absl::Status(status.code(), absl::StrCat(what, ": ", status.message()));
}

absl::StatusOr<core::Pose> PoseFromProto(const v1::Pose& p) {
  const double norm =
      std::sqrt(p.qw() * p.qw() + p.qx() * p.qx() + p.qy() * p.qy() + p.qz() * p.qz());
  if (!convert::IsFinite(p) || std::abs(norm - 1.0) > kMaxQuaternionNormError) {
    return absl::InvalidArgumentError("pose is not finite or its quaternion is not unit");
  }
  return convert::FromProto(p);
}

// Sets `cancelled` when the server-side call is cancelled and then cancels the client call
// registered at that moment, so a job stops whether it is fetching or training.
class CancelWatcher {
 public:
  explicit CancelWatcher(grpc::ServerContext* context)
      : context_(context), thread_([this] { Run(); }) {}
  ~CancelWatcher() {
    {
      absl::MutexLock lock(&mutex_);
      done_ = true;
    }
    wake_.SignalAll();
    thread_.join();
  }

  const std::atomic<bool>& cancelled() const { return cancelled_; }
  void Cancel() { cancelled_ = true; }

  // The client call to cancel along with the job (nullptr: none).
  void SetClientContext(grpc::ClientContext* client) {
    absl::MutexLock lock(&mutex_);
    client_ = client;
    if (client_ != nullptr && cancelled_) client_->TryCancel();
  }

 private:
  void Run() {
    absl::MutexLock lock(&mutex_);
    while (!done_) {
      if (!cancelled_ && context_->IsCancelled()) cancelled_ = true;
      if (cancelled_ && client_ != nullptr) client_->TryCancel();
      wake_.WaitWithTimeout(&mutex_, absl::FromChrono(kCancelPollPeriod));
    }
  }

  grpc::ServerContext* context_;
  std::atomic<bool> cancelled_{false};
  absl::Mutex mutex_;
  absl::CondVar wake_;
  bool done_ ABSL_GUARDED_BY(mutex_) = false;
  grpc::ClientContext* client_ ABSL_GUARDED_BY(mutex_) = nullptr;
  std::thread thread_;
};

// The fetches of one job: bounded by fetch_timeout_s, cancelled with the job.
client::StreamControl FetchControl(const TrainerServiceOptions& options, CancelWatcher& watcher) {
  return {.timeout_s = static_cast<double>(options.fetch_timeout_s),
          .on_context = [&watcher](grpc::ClientContext* context) {
            watcher.SetClientContext(context);
          }};
}

absl::StatusOr<std::vector<TrainingEpisode>> ToEpisodes(
    const google::protobuf::RepeatedPtrField<std::string>& ids,
    std::map<std::string, std::map<uint32_t, TrainingStep>>& steps_by_episode) {
  std::vector<TrainingEpisode> episodes;
  for (const std::string& id : ids) {
    auto found = steps_by_episode.find(id);
    if (found == steps_by_episode.end() || found->second.empty()) {
      Logger()->warn("episode {} has no steps; left out", id);
      continue;
    }
    TrainingEpisode episode;
    episode.episode_id = id;
    for (auto& [index, step] : found->second) episode.steps.push_back(step);
    episodes.push_back(std::move(episode));
  }
  return episodes;
}

// The selection's step choice on the corrected episodes (the server made the episode choice),
// then its exclusion or relabelling before each press. Episodes left without a sampled step are
// dropped.
void SelectCorrectionSteps(const v1::CorrectionSelection& selection,
                           std::vector<TrainingEpisode>& corrected) {
  const bool whole = selection.steps() == v1::CorrectionSelection::STEPS_WHOLE_EPISODE;
  const int excluded = static_cast<int>(selection.exclude_before_press_steps());
  const int relabel = static_cast<int>(selection.relabel_before_press_steps());
  if (relabel > 0) {
    int64_t relabelled = 0;
    for (TrainingEpisode& episode : corrected) {
      relabelled += RelabelStepsBeforePresses(episode, relabel);
    }
    Logger()->info("corrections: {} steps relabelled with the correction of the press after them",
                   relabelled);
  }
  if (whole && excluded == 0) return;
  std::vector<TrainingEpisode> kept;
  int64_t steps = 0, sampled = 0;
  for (TrainingEpisode& episode : corrected) {
    steps += static_cast<int64_t>(episode.steps.size());
    int64_t n =
        whole ? static_cast<int64_t>(episode.steps.size())
              : SelectInterventionSamples(episode, static_cast<int>(selection.context_steps()));
    if (excluded > 0) n = ExcludeStepsBeforePresses(episode, excluded);
    sampled += n;
    if (n > 0) {
      kept.push_back(std::move(episode));
    } else {
      Logger()->info("episode {} has no sampled steps; left out", episode.episode_id);
    }
  }
  Logger()->info(
      "corrections: {} of {} steps sampled ({}, {} context steps, {} excluded before "
      "each press)",
      sampled, steps, whole ? "whole episodes" : "interventions", selection.context_steps(),
      excluded);
  corrected = std::move(kept);
}

absl::StatusOr<Dataset> FetchDataset(const client::ServerClient& server,
                                     const v1::DatasetSpec& spec,
                                     const TrainerServiceOptions& options, CancelWatcher& watcher) {
  v1::ReadStepsRequest request;
  for (const std::string& id : spec.demo_episode_ids()) request.add_episode_ids(id);
  for (const std::string& id : spec.corrected_episode_ids()) request.add_episode_ids(id);
  // Steps keyed by index: ordered, and a step delivered twice counts once.
  std::map<std::string, std::map<uint32_t, TrainingStep>> steps_by_episode;
  if (request.episode_ids_size() > 0) {
    absl::Status conversion = absl::OkStatus();
    const absl::Status read = server.ReadSteps(
        request,
        [&](const v1::StepBatch& batch) {
          for (const v1::StepRecord& record : batch.steps()) {
            absl::StatusOr<TrainingStep> step = StepFromRecord(record);
            if (!step.ok()) {
              conversion = absl::InvalidArgumentError(absl::StrCat("episode ", record.episode_id(),
                                                                   " step ", record.step_index(),
                                                                   ": ", step.status().message()));
              return conversion;
            }
            steps_by_episode[record.episode_id()][record.step_index()] = *step;
          }
          return absl::OkStatus();
        },
        FetchControl(options, watcher));
    if (!conversion.ok()) return conversion;
    if (watcher.cancelled()) return absl::CancelledError("job cancelled while reading steps");
    if (!read.ok()) return WithContext(read, "reading episode steps from the server");
  }
  Dataset dataset;
  DRC_ASSIGN_OR_RETURN(std::vector<TrainingEpisode> demos,
                       ToEpisodes(spec.demo_episode_ids(), steps_by_episode));
  DRC_ASSIGN_OR_RETURN(std::vector<TrainingEpisode> corrected,
                       ToEpisodes(spec.corrected_episode_ids(), steps_by_episode));
  dataset.demos = std::move(demos);
  dataset.corrected = std::move(corrected);
  return dataset;
}

absl::StatusOr<TrainingOptions> OptionsFromRequest(const v1::TrainRequest& request, int threads) {
  const v1::TrainingConfig& c = request.config();
  if (c.use_images()) {
    return absl::InvalidArgumentError(
        "use_images is not supported: this trainer learns from image features only");
  }
  TrainingOptions options;
  options.model = c.model().empty() ? "diffusion" : c.model();
  options.epochs = c.epochs() > 0 ? static_cast<int>(c.epochs()) : kDefaultEpochs;
  if (c.batch_size() > 0) options.batch_size = static_cast<int>(c.batch_size());
  if (c.learning_rate() != 0.0) options.learning_rate = c.learning_rate();
  options.seed = c.seed();
  if (!v1::TrainingConfig::Mixing_IsValid(c.mixing())) {
    return absl::InvalidArgumentError(absl::StrCat("mixing ", c.mixing(), " is not defined"));
  }
  if (c.mixing() == v1::TrainingConfig::MIXING_PROPORTIONAL) {
    options.mixing = BatchMixing::kProportional;
  }
  if (!c.action_frame().empty() && !IsActionFrame(c.action_frame())) {
    return absl::InvalidArgumentError(absl::StrCat(
        "action_frame \"", c.action_frame().substr(0, 32), "\" is not base or gripper"));
  }
  options.action_frame = c.action_frame();
  if (c.prediction_horizon() > 0)
    options.prediction_horizon = static_cast<int>(c.prediction_horizon());
  const int action_horizon = c.action_horizon() > 0 ? static_cast<int>(c.action_horizon()) : 8;
  if (action_horizon > options.prediction_horizon) {
    return absl::InvalidArgumentError(absl::StrCat("action_horizon ", action_horizon,
                                                   " exceeds prediction_horizon ",
                                                   options.prediction_horizon));
  }
  options.model_config.history_lag = action_horizon;
  options.threads = threads;
  options.version = request.version();
  options.parent_version = request.parent_version();
  options.task = request.task();
  options.job_id = request.job_id();
  return options;
}

}  // namespace

absl::StatusOr<TrainingStep> StepFromRecord(const v1::StepRecord& record) {
  TrainingStep step;
  const v1::Observation& o = record.observation();
  if (o.image_features_size() > core::kMaxImageFeatures) {
    return absl::InvalidArgumentError(absl::StrCat(
        o.image_features_size(), " image features, at most ", core::kMaxImageFeatures));
  }
  step.observation.stamp_ns = record.stamp_ns();
  step.observation.feature_count = o.image_features_size();
  for (int i = 0; i < o.image_features_size(); ++i) {
    if (!std::isfinite(o.image_features(i))) {
      return absl::InvalidArgumentError("image feature is not finite");
    }
    step.observation.image_features[i] = o.image_features(i);
  }
  DRC_ASSIGN_OR_RETURN(core::Pose pose, PoseFromProto(o.gripper_pose()));
  step.observation.gripper_pose = pose;
  step.observation.gripper_opening = o.gripper_opening();
  DRC_ASSIGN_OR_RETURN(core::Pose executed, PoseFromProto(record.executed_action().pose()));
  step.executed_action.pose = executed;
  step.executed_action.gripper_opening = record.executed_action().gripper_opening();
  step.segment = core::ClassifyStep(
      record.pedal_held(), record.method() == v1::CORRECTION_METHOD_DRC, record.decay_factor());
  if (!convert::IsFinite(record.offset())) {
    return absl::InvalidArgumentError("offset is not finite");
  }
  step.drc_offset = convert::FromProto(record.offset());
  if (!std::isfinite(step.observation.gripper_opening) ||
      !std::isfinite(step.executed_action.gripper_opening)) {
    return absl::InvalidArgumentError("gripper opening is not finite");
  }
  return step;
}

TrainerService::TrainerService(TrainerServiceOptions options,
                               std::unique_ptr<client::ServerClient> server)
    : options_(std::move(options)), server_(std::move(server)) {}

grpc::Status TrainerService::Train(grpc::ServerContext* context, const v1::TrainRequest* request,
                                   grpc::ServerWriter<v1::TrainUpdate>* writer) {
  if (!options_.accept_token.empty()) {
    const auto it = context->client_metadata().find("authorization");
    const std::string presented = it == context->client_metadata().end()
                                      ? ""
                                      : std::string(it->second.data(), it->second.size());
    if (presented != "Bearer " + options_.accept_token) {
      Logger()->warn("refused a Train call from {}: {}", context->peer(),
                     presented.empty() ? "no token" : "a token that is not --accept-token");
      return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                          "drc-policy: the caller's token is not this trainer's --accept-token "
                          "(drc-server --trainer-token must match it)");
    }
  }
  if (job_running_.exchange(true)) {
    return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                        "the trainer is running another job; retry when it has finished");
  }
  absl::Cleanup job_done = [this] { job_running_ = false; };
  Logger()->info("job {}: version {} from parent \"{}\", {} demo + {} corrected episodes",
                 request->job_id(), request->version(), request->parent_version(),
                 request->dataset().demo_episode_ids_size(),
                 request->dataset().corrected_episode_ids_size());
  absl::StatusOr<TrainingOptions> options = OptionsFromRequest(*request, options_.threads);
  if (!options.ok()) return ToGrpc(options.status());

  CancelWatcher watcher(context);
  absl::StatusOr<Dataset> dataset = FetchDataset(*server_, request->dataset(), options_, watcher);
  if (!dataset.ok()) return ToGrpc(dataset.status());
  SelectCorrectionSteps(request->config().corrections(), dataset->corrected);
  std::string parent;
  if (!request->parent_version().empty()) {
    absl::StatusOr<std::string> fetched =
        server_->GetPolicyArtifact(request->parent_version(), FetchControl(options_, watcher));
    if (watcher.cancelled()) {
      return grpc::Status(grpc::StatusCode::CANCELLED, "job cancelled while fetching the parent");
    }
    if (!fetched.ok()) {
      return ToGrpc(WithContext(fetched.status(), "fetching parent " + request->parent_version()));
    }
    parent = std::move(*fetched);
  }

  auto last_sent = std::chrono::steady_clock::now() - kProgressPeriod;
  const ProgressCallback progress = [&](const TrainingProgress& p) {
    const auto now = std::chrono::steady_clock::now();
    if (p.epoch != 1 && p.epoch != p.total_epochs && now - last_sent < kProgressPeriod) return;
    last_sent = now;
    v1::TrainUpdate update;
    v1::TrainingProgress* out = update.mutable_progress();
    out->set_epoch(p.epoch);
    out->set_total_epochs(p.total_epochs);
    out->set_loss(p.loss);
    out->set_eta_s(p.eta_s);
    if (!writer->Write(update)) watcher.Cancel();  // The client has gone.
  };
  absl::StatusOr<TrainingResult> result =
      TrainPolicy(*dataset, *options, parent, progress, &watcher.cancelled());
  if (!result.ok()) {
    Logger()->warn("job {}: {}", request->job_id(), result.status().ToString());
    return ToGrpc(result.status());
  }
  const std::string& bytes = result->artifact;
  const std::string sha = common::Sha256Hex(bytes);
  for (size_t offset = 0; offset < bytes.size(); offset += options_.chunk_bytes) {
    if (watcher.cancelled()) return grpc::Status(grpc::StatusCode::CANCELLED, "job cancelled");
    v1::TrainUpdate update;
    v1::ArtifactChunk* chunk = update.mutable_artifact();
    const size_t length = std::min(options_.chunk_bytes, bytes.size() - offset);
    chunk->set_offset(offset);
    chunk->set_data(bytes.substr(offset, length));
    chunk->set_total_bytes(bytes.size());
    chunk->set_sha256_hex(sha);
    chunk->set_last(offset + length == bytes.size());
    if (!writer->Write(update)) return grpc::Status(grpc::StatusCode::CANCELLED, "client gone");
  }
  Logger()->info("job {}: sent {} bytes, sha256 {}", request->job_id(), bytes.size(), sha);
  return grpc::Status::OK;
}

absl::Status RunTrainerServer(const TrainerServerOptions& options) {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  if (absl::Status s = address::CheckHostPort(options.listen_address, address::Use::kListen);
      !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("--listen: ", s.message()));
  }
  // Checks --server and the TLS files; connects on the first job.
  DRC_ASSIGN_OR_RETURN(std::unique_ptr<client::ServerClient> data_source,
                       client::ServerClient::Create(options.service.server));
  TrainerService service(options.service, std::move(data_source));
  grpc::ServerBuilder builder;
  int port = 0;
  // A port another process holds is refused, not shared (see drc-server).
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.AddListeningPort(
      options.listen_address,
      options.listen_credentials ? options.listen_credentials : grpc::InsecureServerCredentials(),
      &port);
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || port == 0) {
    return absl::UnavailableError(absl::StrCat("cannot listen on ", options.listen_address,
                                               ": is another process using the port?"));
  }
  const std::string host = options.listen_address.substr(0, options.listen_address.rfind(':'));
  std::printf("drc-policy listening on %s:%d\n", host.c_str(), port);
  std::fflush(stdout);
  Logger()->info("serving Trainer on {}:{}, data from {}", host, port,
                 options.service.server.server);
  int received = 0;
  sigwait(&signals, &received);
  Logger()->info("signal {}: shutting down", received);
  // Cancels running calls, whose jobs then stop at their next batch.
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  return absl::OkStatus();
}

}  // namespace drc::policy
