#include "server/training.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <future>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/synchronization/mutex.h"
#include "common/log.h"
#include "common/sha256.h"
#include "core/status_macros.h"
#include "policy_service/artifact.h"
#include "server/convert.h"

namespace drc::server {
namespace {

std::shared_ptr<spdlog::logger> Log() { return common::ComponentLogger("server"); }

bool Finished(v1::JobState s) {
  return s == v1::JOB_STATE_SUCCEEDED || s == v1::JOB_STATE_FAILED || s == v1::JOB_STATE_CANCELLED;
}

absl::Status ValidateConfig(const v1::TrainingConfig& c) {
  if (!c.model().empty() && c.model() != "diffusion" && c.model() != "mlp") {
    return absl::InvalidArgumentError(
        absl::StrCat("model '", c.model().substr(0, 32), "' is not diffusion or mlp"));
  }
  if (!std::isfinite(c.learning_rate()) || c.learning_rate() < 0 || c.learning_rate() > 1) {
    return absl::InvalidArgumentError("learning_rate must be in [0, 1] (0 = default)");
  }
  if (c.epochs() > 1'000'000) return absl::InvalidArgumentError("epochs exceeds 1000000");
  if (c.batch_size() > 65536) return absl::InvalidArgumentError("batch_size exceeds 65536");
  if (c.prediction_horizon() > 64) return absl::InvalidArgumentError("prediction_horizon > 64");
  if (c.action_horizon() > 64 ||
      (c.prediction_horizon() != 0 && c.action_horizon() > c.prediction_horizon())) {
    return absl::InvalidArgumentError("action_horizon must not exceed prediction_horizon");
  }
  if (!v1::TrainingConfig::Mixing_IsValid(c.mixing())) {
    return absl::InvalidArgumentError(
        absl::StrCat("mixing ", c.mixing(), " is not DEFAULT, EQUAL or PROPORTIONAL"));
  }
  if (!c.action_frame().empty() && !policy::IsActionFrame(c.action_frame())) {
    return absl::InvalidArgumentError(
        absl::StrCat("action_frame '", c.action_frame().substr(0, 32), "' is not base or gripper"));
  }
  const v1::CorrectionSelection& corrections = c.corrections();
  if (!v1::CorrectionSelection::Steps_IsValid(corrections.steps())) {
    return absl::InvalidArgumentError(
        "corrections.steps must be DEFAULT, WHOLE_EPISODE or INTERVENTIONS");
  }
  if (corrections.context_steps() > 1000) {
    return absl::InvalidArgumentError("corrections.context_steps exceeds 1000");
  }
  DRC_RETURN_IF_ERROR(ValidateBeforePressChoice(
      corrections.exclude_before_press_steps(), "corrections.exclude_before_press_steps",
      corrections.relabel_before_press_steps(), "corrections.relabel_before_press_steps"));
  if (corrections.has_min_outcome_score() &&
      !(corrections.min_outcome_score() >= 0.0 && corrections.min_outcome_score() <= 1.0)) {
    return absl::InvalidArgumentError("corrections.min_outcome_score must be in [0, 1]");
  }
  for (int method : corrections.methods()) {
    if (method != v1::CORRECTION_METHOD_DRC && method != v1::CORRECTION_METHOD_ABSOLUTE) {
      return absl::InvalidArgumentError(
          absl::StrCat("corrections.methods: ", method, " is not DRC or ABSOLUTE"));
    }
  }
  return absl::OkStatus();
}

// Whether a corrected episode passes the selection's episode choice (method and outcome).
bool Selected(const v1::CorrectionSelection& selection, const storage::EpisodeRow& episode) {
  const bool method_counts = selection.methods().empty() ||
                             std::find(selection.methods().begin(), selection.methods().end(),
                                       episode.start.method) != selection.methods().end();
  if (!method_counts || !episode.ended) return false;
  return !selection.has_min_outcome_score() ||
         episode.outcome_score >= selection.min_outcome_score();
}

// Runs `work` on the writer and waits for its commit (the worker thread may block).
absl::Status WriteAndWait(storage::Writer* writer,
                          std::function<absl::Status(storage::Store&)> work) {
  auto result = std::make_shared<absl::Status>();
  std::promise<absl::Status> done;
  std::future<absl::Status> wait = done.get_future();
  absl::Status submitted = writer->Submit(
      [result, work = std::move(work)](storage::Store& store) { *result = work(store); },
      [result, &done](const absl::Status& commit) {
        done.set_value(commit.ok() ? *result : commit);
      });
  if (!submitted.ok()) return submitted;
  return wait.get();
}

}  // namespace

TrainingManager::TrainingManager(TrainingOptions options, storage::Writer* writer,
                                 std::unique_ptr<storage::Store> worker_store, Hub* hub,
                                 Metrics* metrics, Clock clock)
    : options_(std::move(options)),
      writer_(writer),
      store_(std::move(worker_store)),
      hub_(hub),
      metrics_(metrics),
      clock_(std::move(clock)) {
  if (has_trainer()) {
    auto credentials = options_.trainer_credentials ? options_.trainer_credentials
                                                    : grpc::InsecureChannelCredentials();
    stub_ = v1::Trainer::NewStub(grpc::CreateChannel(options_.trainer_address, credentials));
  }
}

TrainingManager::~TrainingManager() { Stop(); }

absl::Status TrainingManager::Start() {
  DRC_ASSIGN_OR_RETURN(std::vector<storage::JobRow> rows, store_->ListJobs(0, 0));
  absl::MutexLock lock(&mu_);
  for (const storage::JobRow& row : rows) {
    v1::TrainingJob job = ToProto(row);
    if (!Finished(job.state())) {
      job.set_state(v1::JOB_STATE_FAILED);
      job.set_error("the server restarted while the job was queued or running");
      job.set_finished_ns(clock_());
      UpdateLocked(job, true);
    } else {
      jobs_[job.job_id()] = job;
    }
    uint64_t number = 0;
    if (job.job_id().rfind("job-", 0) == 0 && absl::SimpleAtoi(job.job_id().substr(4), &number)) {
      next_job_number_ = std::max(next_job_number_, number + 1);
    }
  }
  PublishJobCountsLocked();
  stopping_ = false;
  thread_ = std::thread([this] { Loop(); });
  return absl::OkStatus();
}

void TrainingManager::Stop() {
  {
    absl::MutexLock lock(&mu_);
    stopping_ = true;
    cancel_running_ = true;
    if (running_context_ != nullptr) running_context_->TryCancel();
  }
  wake_.SignalAll();
  if (thread_.joinable()) thread_.join();
}

void TrainingManager::UpdateLocked(const v1::TrainingJob& job, bool persist) {
  jobs_[job.job_id()] = job;
  for (auto& [id, watcher] : watchers_) {
    if (watcher.job_id == job.job_id()) watcher.on_change(job);
  }
  if (persist) {
    storage::JobRow row = ToRow(job);
    absl::Status s = writer_->Submit(
        [row](storage::Store& store) {
          absl::Status r = store.PutJob(row);
          if (!r.ok()) Log()->error("job {}: {}", row.job_id, r.ToString());
        },
        nullptr);
    if (!s.ok()) Log()->warn("job {} not stored: {}", job.job_id(), s.ToString());
  }
  PublishJobCountsLocked();
}

void TrainingManager::PublishJobCountsLocked() {
  if (metrics_ == nullptr) return;
  int counts[6] = {0, 0, 0, 0, 0, 0};
  for (const auto& [id, job] : jobs_) {
    if (job.state() >= 0 && job.state() <= 5) ++counts[job.state()];
  }
  metrics_->SetJobs(counts[1], counts[2], counts[3], counts[4], counts[5]);
}

absl::StatusOr<v1::TrainingJob> TrainingManager::Trigger(const v1::TriggerTrainingRequest& request,
                                                         const std::string& trigger,
                                                         storage::Store& store) {
  if (!has_trainer()) {
    return absl::FailedPreconditionError(
        "no trainer is configured: start drc-server with --trainer HOST:PORT (drc-policy)");
  }
  if (request.task().empty()) return absl::InvalidArgumentError("task is required");
  if (request.task().size() > kMaxTextLength || request.object().size() > kMaxTextLength) {
    return absl::InvalidArgumentError("task or object name too long");
  }
  absl::Status valid = ValidateConfig(request.config());
  if (!valid.ok()) return valid;
  v1::DatasetSpec dataset = request.dataset();
  for (const auto* ids : {&dataset.demo_episode_ids(), &dataset.corrected_episode_ids()}) {
    if (ids->size() > 100000) return absl::InvalidArgumentError("dataset too large");
    for (const std::string& id : *ids) {
      absl::Status s = ValidateId("episode id", id);
      if (!s.ok()) return s;
      // A policy learns one task: an episode of another would teach it the wrong motion.
      absl::StatusOr<storage::EpisodeRow> episode = store.GetEpisode(id);
      if (!episode.ok()) {
        return absl::NotFoundError(absl::StrCat("dataset episode '", id, "' is not stored"));
      }
      if (episode->start.task != request.task()) {
        return absl::InvalidArgumentError(
            absl::StrCat("dataset episode '", id, "' is a '", episode->start.task,
                         "' episode; this job trains '", request.task(), "'"));
      }
    }
  }
  if (dataset.demo_episode_ids().empty() && dataset.corrected_episode_ids().empty()) {
    DRC_ASSIGN_OR_RETURN(
        std::vector<std::string> demos,
        store.EpisodeIds(v1::DATASET_TAG_DEMO, request.task(), request.object(), true));
    DRC_ASSIGN_OR_RETURN(
        std::vector<std::string> corrected,
        store.EpisodeIds(v1::DATASET_TAG_CORRECTED, request.task(), request.object(), true));
    for (std::string& id : demos) dataset.add_demo_episode_ids(std::move(id));
    for (std::string& id : corrected) dataset.add_corrected_episode_ids(std::move(id));
  }
  // The selection's episode choice, on explicit and automatic datasets alike; the job records
  // the episodes it kept.
  int left_out = 0;
  {
    google::protobuf::RepeatedPtrField<std::string> kept;
    for (const std::string& id : dataset.corrected_episode_ids()) {
      DRC_ASSIGN_OR_RETURN(storage::EpisodeRow episode, store.GetEpisode(id));
      if (Selected(request.config().corrections(), episode)) {
        *kept.Add() = id;
      } else {
        ++left_out;
      }
    }
    dataset.mutable_corrected_episode_ids()->Swap(&kept);
  }
  if (dataset.demo_episode_ids().empty() && dataset.corrected_episode_ids().empty()) {
    // Name the tasks that do have episodes: a misspelt task is the usual cause.
    DRC_ASSIGN_OR_RETURN(std::vector<std::string> tasks, store.EndedTasks());
    const bool known = std::find(tasks.begin(), tasks.end(), request.task()) != tasks.end();
    std::string hint;
    if (tasks.empty()) {
      hint = "; the store has no ended episodes yet";
    } else if (!known) {
      hint =
          absl::StrCat("; unknown task: the stored episodes are of ", absl::StrJoin(tasks, ", "));
    }
    return absl::FailedPreconditionError(absl::StrCat(
        "the dataset is empty: no ended demo or corrected episodes of task '", request.task(), "'",
        request.object().empty() ? "" : absl::StrCat(" with object '", request.object(), "'"),
        left_out == 0 ? ""
                      : absl::StrCat(" (the correction selection left out ", left_out,
                                     " corrected episodes)"),
        hint));
  }
  std::string base;
  if (request.base_policy_version() == "none") {
    base = "";
  } else if (request.base_policy_version().empty()) {
    DRC_ASSIGN_OR_RETURN(std::vector<storage::PolicyRow> policies,
                         store.ListPolicies(request.task()));
    // The newest version drc trained: an imported policy (a TorchScript module) has no
    // weights drc's trainer can continue from.
    for (const storage::PolicyRow& row : policies) {
      if (row.model != "torchscript") base = row.version;
    }
  } else {
    absl::Status s = ValidateId("base_policy_version", request.base_policy_version());
    if (!s.ok()) return s;
    DRC_ASSIGN_OR_RETURN(storage::PolicyRow policy,
                         store.GetPolicy(request.base_policy_version(), false));
    if (policy.model == "torchscript") {
      return absl::FailedPreconditionError(
          absl::StrCat(policy.version,
                       " was imported (TorchScript); drc's trainer cannot warm-start from "
                       "it: name a version drc trained, or 'none' to train from scratch"));
    }
    base = policy.version;
  }
  v1::TrainingJob job;
  {
    absl::MutexLock lock(&mu_);
    if (stopping_) return absl::UnavailableError("the server is shutting down");
    job.set_job_id(absl::StrCat("job-", next_job_number_++));
    job.set_state(v1::JOB_STATE_QUEUED);
    job.set_trigger(trigger);
    job.set_task(request.task());
    job.set_base_policy_version(base);
    *job.mutable_dataset() = dataset;
    *job.mutable_config() = request.config();
    job.set_created_ns(clock_());
    job.set_deploy_on_success(request.deploy_on_success());
    UpdateLocked(job, true);
    events_.push_back(Event{job.job_id(), ""});
  }
  wake_.Signal();
  Log()->info(
      "{} queued ({}, task {}, {} demo + {} corrected episodes ({} left out by the selection), "
      "base '{}')",
      job.job_id(), trigger, job.task(), dataset.demo_episode_ids_size(),
      dataset.corrected_episode_ids_size(), left_out, base);
  return job;
}

absl::StatusOr<v1::TrainingJob> TrainingManager::Get(const std::string& job_id) {
  absl::MutexLock lock(&mu_);
  auto it = jobs_.find(job_id);
  if (it == jobs_.end()) return absl::NotFoundError(absl::StrCat("no training job ", job_id));
  return it->second;
}

std::vector<v1::TrainingJob> TrainingManager::List(v1::JobState state, uint32_t limit) {
  std::vector<v1::TrainingJob> out;
  {
    absl::MutexLock lock(&mu_);
    for (const auto& [id, job] : jobs_) {
      if (state == v1::JOB_STATE_UNSPECIFIED || job.state() == state) out.push_back(job);
    }
  }
  std::sort(out.begin(), out.end(), [](const v1::TrainingJob& a, const v1::TrainingJob& b) {
    return a.created_ns() != b.created_ns() ? a.created_ns() > b.created_ns()
                                            : a.job_id() > b.job_id();
  });
  if (limit > 0 && out.size() > limit) out.resize(limit);
  return out;
}

absl::StatusOr<v1::TrainingJob> TrainingManager::Cancel(const std::string& job_id) {
  absl::MutexLock lock(&mu_);
  auto it = jobs_.find(job_id);
  if (it == jobs_.end()) return absl::NotFoundError(absl::StrCat("no training job ", job_id));
  v1::TrainingJob job = it->second;
  if (Finished(job.state())) {
    return absl::FailedPreconditionError(
        absl::StrCat(job_id, " has already finished (", v1::JobState_Name(job.state()), ")"));
  }
  if (job.state() == v1::JOB_STATE_QUEUED) {
    job.set_state(v1::JOB_STATE_CANCELLED);
    job.set_finished_ns(clock_());
    job.set_error("cancelled before it started");
    UpdateLocked(job, true);
    return job;
  }
  // Running: the worker sees the cancellation when the trainer call ends.
  if (running_job_ == job_id) {
    cancel_running_ = true;
    if (running_context_ != nullptr) running_context_->TryCancel();
  }
  return job;
}

uint64_t TrainingManager::Watch(const std::string& job_id,
                                std::function<void(const v1::TrainingJob&)> on_change) {
  absl::MutexLock lock(&mu_);
  auto it = jobs_.find(job_id);
  if (it == jobs_.end()) return 0;
  on_change(it->second);
  uint64_t id = next_watch_id_++;
  watchers_[id] = Watcher{job_id, std::move(on_change)};
  return id;
}

void TrainingManager::Unwatch(uint64_t watch_id) {
  absl::MutexLock lock(&mu_);
  watchers_.erase(watch_id);
}

void TrainingManager::OnCorrectedEpisodeEnded(const std::string& task) {
  if (options_.retrain_every <= 0) return;
  {
    absl::MutexLock lock(&mu_);
    if (stopping_) return;
    events_.push_back(Event{"", task});
  }
  wake_.Signal();
}

void TrainingManager::Loop() {
  for (;;) {
    Event event;
    {
      absl::MutexLock lock(&mu_);
      while (!stopping_ && events_.empty()) wake_.Wait(&mu_);
      if (stopping_) return;
      event = std::move(events_.front());
      events_.pop_front();
    }
    if (!event.run_job_id.empty()) {
      RunJob(event.run_job_id);
    } else {
      AutoTrigger(event.episode_task);
    }
  }
}

absl::StatusOr<v1::TriggerTrainingRequest> TrainingManager::AutoRequest(
    const std::string& task, storage::Store& store) const {
  v1::TriggerTrainingRequest request;
  request.set_task(task);
  request.set_deploy_on_success(true);
  DRC_ASSIGN_OR_RETURN(*request.mutable_config()->mutable_corrections(),
                       convert::CorrectionSelectionNamed(
                           convert::CorrectionModeFor(options_.retraining.corrections, task)));
  request.mutable_config()->mutable_corrections()->set_exclude_before_press_steps(
      options_.retraining.exclude_before_press_steps);
  request.mutable_config()->mutable_corrections()->set_relabel_before_press_steps(
      options_.retraining.relabel_before_press_steps);
  request.mutable_config()->set_epochs(options_.retraining.epochs);
  // The parent: the newest policy drc trained from scratch for the task ("pretrained": the
  // latest pretraining), or the newest drc trained at all (the listing is oldest first; an
  // imported TorchScript module has no weights to continue from).
  DRC_ASSIGN_OR_RETURN(std::vector<storage::PolicyRow> policies, store.ListPolicies(task));
  std::string parent;
  for (const storage::PolicyRow& row : policies) {
    if (row.model == "torchscript") continue;
    if (options_.retraining.from == "newest" || row.parent_version.empty()) parent = row.version;
  }
  if (parent.empty()) {
    // None yet: from scratch, in the configured frame.
    request.set_base_policy_version("none");
    request.mutable_config()->set_action_frame(options_.retraining.action_frame);
  } else {
    // A warm start keeps its parent's frame (TrainingConfig.action_frame "": the trainer refuses
    // to change it).
    request.set_base_policy_version(parent);
  }
  return request;
}

void TrainingManager::AutoTrigger(const std::string& task) {
  absl::StatusOr<std::vector<std::string>> corrected =
      store_->EpisodeIds(v1::DATASET_TAG_CORRECTED, task, "", true);
  if (!corrected.ok()) {
    Log()->error("auto trigger: {}", corrected.status().ToString());
    return;
  }
  std::string key = absl::StrCat("auto_train_watermark:", task);
  absl::StatusOr<std::string> mark = store_->GetMeta(key, "0");
  int64_t watermark = 0;
  if (!mark.ok() || !absl::SimpleAtoi(*mark, &watermark)) watermark = 0;
  int64_t total = static_cast<int64_t>(corrected->size());
  if (total - watermark < options_.retrain_every) return;
  absl::Status stored = WriteAndWait(writer_, [key, total](storage::Store& store) {
    return store.PutMeta(key, absl::StrCat(total));
  });
  if (!stored.ok()) {
    Log()->error("auto trigger: {}", stored.ToString());
    return;
  }
  std::string trigger = absl::StrCat("auto: ", total - watermark, " corrected episodes");
  absl::StatusOr<v1::TrainingJob> job = [&]() -> absl::StatusOr<v1::TrainingJob> {
    DRC_ASSIGN_OR_RETURN(v1::TriggerTrainingRequest request, AutoRequest(task, *store_));
    return Trigger(request, trigger, *store_);
  }();
  if (job.ok()) return;
  // Make the missed retraining visible as a failed job rather than only a log line.
  Log()->warn("auto trigger for {}: {}", task, job.status().ToString());
  absl::MutexLock lock(&mu_);
  v1::TrainingJob failed;
  failed.set_job_id(absl::StrCat("job-", next_job_number_++));
  failed.set_state(v1::JOB_STATE_FAILED);
  failed.set_trigger(trigger);
  failed.set_task(task);
  failed.set_deploy_on_success(true);
  failed.set_error(job.status().ToString());
  failed.set_created_ns(clock_());
  failed.set_finished_ns(clock_());
  UpdateLocked(failed, true);
}

void TrainingManager::RunJob(const std::string& job_id) {
  v1::TrainingJob job;
  grpc::ClientContext context;
  {
    absl::MutexLock lock(&mu_);
    auto it = jobs_.find(job_id);
    if (it == jobs_.end() || it->second.state() != v1::JOB_STATE_QUEUED) return;
    job = it->second;
    job.set_state(v1::JOB_STATE_RUNNING);
    job.set_started_ns(clock_());
    running_job_ = job_id;
    running_context_ = &context;
    cancel_running_ = false;
    UpdateLocked(job, true);
  }
  auto finish = [&](v1::JobState state, const std::string& error) {
    absl::MutexLock lock(&mu_);
    job.set_state(state);
    job.set_error(error);
    job.set_finished_ns(clock_());
    running_job_.clear();
    running_context_ = nullptr;
    UpdateLocked(job, true);
    if (state == v1::JOB_STATE_SUCCEEDED) {
      Log()->info("{} succeeded: {}", job_id, job.result_policy_version());
    } else {
      Log()->warn("{} {}: {}", job_id, v1::JobState_Name(state), error);
    }
  };

  absl::StatusOr<std::string> reserved;
  {
    absl::MutexLock lock(&mu_);
    reserved = ReserveVersionLocked(*store_);
  }
  if (!reserved.ok()) return finish(v1::JOB_STATE_FAILED, reserved.status().ToString());
  const std::string version = *reserved;

  v1::TrainRequest request;
  request.set_job_id(job_id);
  request.set_version(version);
  request.set_parent_version(job.base_policy_version());
  request.set_task(job.task());
  *request.mutable_dataset() = job.dataset();
  *request.mutable_config() = job.config();
  if (!options_.trainer_token.empty()) {
    context.AddMetadata("authorization", absl::StrCat("Bearer ", options_.trainer_token));
  }
  std::unique_ptr<grpc::ClientReader<v1::TrainUpdate>> reader = stub_->Train(&context, request);
  v1::TrainUpdate update;
  std::string artifact;
  std::string sha256_hex;
  bool last = false;
  std::string stream_error;
  int64_t started = clock_();
  int64_t last_persist = 0;
  while (reader->Read(&update)) {
    if (update.has_progress()) {
      absl::MutexLock lock(&mu_);
      *job.mutable_progress() = update.progress();
      int64_t now = clock_();
      bool persist = now - last_persist > 1'000'000'000;
      if (persist) last_persist = now;
      UpdateLocked(job, persist);
    } else if (update.has_artifact()) {
      const v1::ArtifactChunk& chunk = update.artifact();
      if (chunk.offset() != artifact.size()) {
        stream_error = absl::StrCat("artifact chunk at offset ", chunk.offset(), " but ",
                                    artifact.size(), " bytes received so far");
        context.TryCancel();
        break;
      }
      if (artifact.size() + chunk.data().size() > (1ull << 31)) {
        stream_error = "artifact exceeds 2 GiB";
        context.TryCancel();
        break;
      }
      artifact += chunk.data();
      if (!chunk.sha256_hex().empty()) sha256_hex = chunk.sha256_hex();
      last = last || chunk.last();
    }
  }
  grpc::Status status = reader->Finish();
  bool cancelled;
  {
    absl::MutexLock lock(&mu_);
    cancelled = cancel_running_;
  }
  if (cancelled) return finish(v1::JOB_STATE_CANCELLED, "cancelled");
  if (!stream_error.empty()) return finish(v1::JOB_STATE_FAILED, "trainer: " + stream_error);
  if (!status.ok()) {
    return finish(
        v1::JOB_STATE_FAILED,
        absl::StrCat("trainer: ",
                     absl::StatusCodeToString(static_cast<absl::StatusCode>(status.error_code())),
                     ": ", status.error_message()));
  }
  if (!last || artifact.empty()) {
    return finish(v1::JOB_STATE_FAILED, "trainer: the stream ended without a complete artifact");
  }
  std::string digest = common::Sha256Hex(artifact);
  if (digest != sha256_hex) {
    return finish(v1::JOB_STATE_FAILED, absl::StrCat("trainer: artifact sha256 ", digest,
                                                     " does not match the stated ", sha256_hex));
  }
  auto policy = std::make_shared<storage::PolicyRow>();
  policy->version = version;
  policy->parent_version = job.base_policy_version();
  policy->training_job_id = job_id;
  policy->sha256_hex = digest;
  policy->size_bytes = artifact.size();
  policy->model = job.config().model().empty() ? "diffusion" : job.config().model();
  policy->task = job.task();
  policy->created_ns = clock_();
  policy->metrics["final_loss"] = job.progress().loss();
  policy->metrics["epochs"] = job.progress().epoch();
  policy->metrics["train_seconds"] = (clock_() - started) * 1e-9;
  policy->metrics["demo_episodes"] = job.dataset().demo_episode_ids_size();
  policy->metrics["corrected_episodes"] = job.dataset().corrected_episode_ids_size();
  policy->artifact = std::move(artifact);
  absl::Status stored =
      WriteAndWait(writer_, [policy](storage::Store& store) { return store.PutPolicy(*policy); });
  if (!stored.ok()) return finish(v1::JOB_STATE_FAILED, "storing the policy: " + stored.ToString());
  job.set_result_policy_version(version);
  finish(v1::JOB_STATE_SUCCEEDED, "");
  if (job.deploy_on_success()) {
    absl::StatusOr<std::vector<std::string>> arms =
        hub_->Deploy(policy, {}, absl::StrCat("training ", job_id));
    if (!arms.ok())
      Log()->warn("{}: deploy of {} failed: {}", job_id, version, arms.status().ToString());
  }
}

absl::StatusOr<std::string> TrainingManager::ReserveVersionLocked(storage::Store& store) {
  DRC_ASSIGN_OR_RETURN(int stored, store.MaxPolicyNumber());
  reserved_version_number_ = std::max(reserved_version_number_, stored) + 1;
  return absl::StrCat("v", reserved_version_number_);
}

absl::StatusOr<storage::PolicyRow> TrainingManager::StoreImported(std::string_view artifact,
                                                                  const std::string& source,
                                                                  storage::Store& store) {
  DRC_ASSIGN_OR_RETURN(policy::Artifact decoded, policy::DecodeArtifact(artifact));
  policy::ArtifactMetadata& metadata = decoded.metadata;
  if (!metadata.version.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("the artifact already names version \"", metadata.version,
                     "\"; an imported policy gets its version from this server (leave it empty)"));
  }
  if (metadata.task.empty()) {
    return absl::InvalidArgumentError(
        "the artifact names no task (drc-console policies import "
        "--task TASK)");
  }
  absl::StatusOr<std::string> version;
  {
    absl::MutexLock lock(&mu_);
    version = ReserveVersionLocked(store);
  }
  if (!version.ok()) return version.status();
  metadata.version = *version;
  auto stored = std::make_shared<storage::PolicyRow>();
  stored->artifact = policy::EncodeArtifact(metadata, decoded.payload);
  stored->version = *version;
  stored->parent_version = metadata.parent_version;
  stored->sha256_hex = common::Sha256Hex(stored->artifact);
  stored->size_bytes = stored->artifact.size();
  stored->model = metadata.spec.model;
  stored->task = metadata.task;
  stored->created_ns = clock_();
  stored->metrics["imported"] = 1.0;
  if (metadata.epochs > 0) stored->metrics["epochs"] = metadata.epochs;
  if (!metadata.loss_curve.empty()) stored->metrics["final_loss"] = metadata.loss_curve.back();
  DRC_RETURN_IF_ERROR(
      WriteAndWait(writer_, [stored](storage::Store& s) { return s.PutPolicy(*stored); }));
  Log()->info("imported {} ({} model for {}, {} bytes) from {}", stored->version, stored->model,
              stored->task, stored->size_bytes, source.empty() ? "an unnamed source" : source);
  storage::PolicyRow row = *stored;
  row.artifact.clear();
  return row;
}

}  // namespace drc::server
