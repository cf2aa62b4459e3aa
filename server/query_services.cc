#include "server/query_services.h"

#include <algorithm>
#include <deque>
#include <memory>
#include <optional>

#include "absl/base/thread_annotations.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "core/status_macros.h"
#include "proto/limits.h"
#include "server/convert.h"
#include "server/training.h"

namespace drc::server {
namespace {

constexpr std::initializer_list<Role> kAnyRole = {Role::kOperator, Role::kViewer, Role::kArm,
                                                  Role::kTrainer};

// Finishes `reactor` (a unary or streaming one) with the caller's error, or returns the caller.
template <typename Reactor>
std::optional<Caller> Authorize(const ServiceDeps& deps, grpc::CallbackServerContext* context,
                                Reactor* reactor, std::initializer_list<Role> roles) {
  absl::StatusOr<Caller> caller = deps.tokens->Check(*context, roles);
  if (!caller.ok()) {
    reactor->Finish(ToGrpc(caller.status()));
    return std::nullopt;
  }
  return *caller;
}

// Runs `work` on a reader thread and finishes `reactor` with its status.
void OnReader(const ServiceDeps& deps, grpc::ServerUnaryReactor* reactor,
              std::function<absl::Status(storage::Store&)> work) {
  bool posted = deps.readers->Post([reactor, work = std::move(work)](storage::Store& store) {
    reactor->Finish(ToGrpc(work(store)));
  });
  if (!posted) reactor->Finish(grpc::Status(grpc::StatusCode::UNAVAILABLE, "shutting down"));
}

// A server stream whose messages come from a producer that runs on the reader pool: the next
// message is produced only after the previous write completed (one in flight, bounded memory).
template <typename Message>
class PagedWriter : public grpc::ServerWriteReactor<Message> {
 public:
  // Fills `out` with the next message and returns true, returns false at the end, or an error.
  using Producer = std::function<absl::StatusOr<bool>(storage::Store& store, Message* out)>;

  // A stream that ends at once with `precheck` when that is an error, else sends what
  // `producer` makes. gRPC owns the reactor returned (OnDone deletes it).
  static PagedWriter* Start(const ServiceDeps& deps, const absl::Status& precheck,
                            Producer producer) {
    auto* writer = new PagedWriter(deps, std::move(producer));
    if (precheck.ok()) {
      writer->Next();
    } else {
      writer->Finish(ToGrpc(precheck));
    }
    return writer;
  }

  void OnWriteDone(bool ok) override {
    if (!ok) {
      this->Finish(grpc::Status(grpc::StatusCode::CANCELLED, "the client went away"));
      return;
    }
    Next();
  }
  void OnDone() override { delete this; }

 private:
  PagedWriter(const ServiceDeps& deps, Producer producer)
      : deps_(deps), producer_(std::move(producer)) {}

  void Next() {
    bool posted = deps_.readers->Post([this](storage::Store& store) {
      absl::StatusOr<bool> more = producer_(store, &message_);
      if (!more.ok()) {
        this->Finish(ToGrpc(more.status()));
      } else if (!*more) {
        this->Finish(grpc::Status::OK);
      } else {
        this->StartWrite(&message_);
      }
    });
    if (!posted) this->Finish(grpc::Status(grpc::StatusCode::UNAVAILABLE, "shutting down"));
  }

  const ServiceDeps& deps_;
  Producer producer_;
  Message message_;
};

absl::Status ValidateIds(const std::string& what,
                         const google::protobuf::RepeatedPtrField<std::string>& ids,
                         int max_count) {
  if (ids.size() > max_count) {
    return absl::InvalidArgumentError(absl::StrCat("more than ", max_count, " ", what, "s"));
  }
  for (const std::string& id : ids) {
    absl::Status s = ValidateId(what, id);
    if (!s.ok()) return s;
  }
  return absl::OkStatus();
}

}  // namespace

// --- Episodes -------------------------------------------------------------------------------

grpc::ServerUnaryReactor* EpisodesService::ListEpisodes(grpc::CallbackServerContext* context,
                                                        const v1::ListEpisodesRequest* request,
                                                        v1::ListEpisodesResponse* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  if (!Authorize(deps_, context, reactor, kAnyRole)) return reactor;
  absl::Status valid = ValidateFilter(request->filter());
  int offset = 0;
  if (valid.ok() && !request->page().page_token().empty() &&
      (!absl::SimpleAtoi(request->page().page_token(), &offset) || offset < 0)) {
    valid = absl::InvalidArgumentError("page_token is not one this server returned");
  }
  if (!valid.ok()) {
    reactor->Finish(ToGrpc(valid));
    return reactor;
  }
  uint32_t size = request->page().page_size();
  int page = static_cast<int>(size == 0 ? 100 : std::min<uint32_t>(size, 10000));
  storage::EpisodeFilter filter = ToFilter(request->filter());
  OnReader(deps_, reactor, [=](storage::Store& store) -> absl::Status {
    DRC_ASSIGN_OR_RETURN(std::vector<storage::EpisodeRow> rows,
                         store.ListEpisodes(filter, page + 1, offset));
    for (int i = 0; i < static_cast<int>(rows.size()) && i < page; ++i) {
      *response->add_episodes() = ToProto(rows[i]);
    }
    if (static_cast<int>(rows.size()) > page) {
      response->set_next_page_token(absl::StrCat(offset + page));
    }
    return absl::OkStatus();
  });
  return reactor;
}

grpc::ServerUnaryReactor* EpisodesService::GetEpisode(grpc::CallbackServerContext* context,
                                                      const v1::GetEpisodeRequest* request,
                                                      v1::GetEpisodeResponse* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  if (!Authorize(deps_, context, reactor, kAnyRole)) return reactor;
  absl::Status valid = ValidateId("episode_id", request->episode_id());
  if (!valid.ok()) {
    reactor->Finish(ToGrpc(valid));
    return reactor;
  }
  std::string id = request->episode_id();
  bool images = request->include_images();
  OnReader(deps_, reactor, [=](storage::Store& store) -> absl::Status {
    DRC_ASSIGN_OR_RETURN(storage::EpisodeRow row, store.GetEpisode(id));
    *response->mutable_episode() = ToProto(row);
    DRC_ASSIGN_OR_RETURN(std::vector<storage::StepRow> steps, store.ReadSteps(id, -1, 0, images));
    for (const storage::StepRow& s : steps) {
      *response->add_steps() = ToProto(s);
      response->add_step_segments(static_cast<v1::StepSegment>(s.segment));
    }
    return absl::OkStatus();
  });
  return reactor;
}

grpc::ServerUnaryReactor* EpisodesService::MarkEpisode(grpc::CallbackServerContext* context,
                                                       const v1::MarkEpisodeRequest* request,
                                                       v1::EpisodeSummary* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  std::optional<Caller> caller = Authorize(deps_, context, reactor, {Role::kOperator});
  if (!caller) return reactor;
  absl::Status valid = ValidateId("episode_id", request->episode_id());
  if (valid.ok() && !storage::IsOperatorOutcome(request->outcome())) {
    valid = absl::InvalidArgumentError(
        absl::StrCat("outcome '", request->outcome().substr(0, 32),
                     "' is not success, partial or failure (or empty to clear the mark)"));
  }
  if (!valid.ok()) {
    reactor->Finish(ToGrpc(valid));
    return reactor;
  }
  // On the writer, so the mark is durable before the answer, and audited with who gave it.
  auto result = std::make_shared<absl::StatusOr<storage::EpisodeRow>>();
  const std::string id = request->episode_id();
  const std::string outcome = request->outcome();
  const std::string actor = caller->name;
  const int64_t now_ns = deps_.clock ? deps_.clock() : 0;
  absl::Status submitted = deps_.writer->Submit(
      [=](storage::Store& store) {
        *result = store.MarkEpisode(id, outcome);
        if (result->ok()) {
          absl::Status audit =
              store.AppendAudit({0, now_ns, actor, (*result)->start.arm_id, "mark_episode",
                                 absl::StrCat(id, " ", outcome.empty() ? "(cleared)" : outcome)});
          if (!audit.ok()) *result = audit;
        }
      },
      [=](const absl::Status& commit) {
        if (!commit.ok()) {
          reactor->Finish(ToGrpc(commit));
        } else if (!result->ok()) {
          reactor->Finish(ToGrpc(result->status()));
        } else {
          *response = ToProto(**result);
          reactor->Finish(grpc::Status::OK);
        }
      });
  if (!submitted.ok()) reactor->Finish(ToGrpc(submitted));
  return reactor;
}

grpc::ServerUnaryReactor* EpisodesService::GetStats(grpc::CallbackServerContext* context,
                                                    const v1::GetStatsRequest* request,
                                                    v1::GetStatsResponse* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  if (!Authorize(deps_, context, reactor, kAnyRole)) return reactor;
  absl::Status valid = ValidateFilter(request->filter());
  if (!valid.ok()) {
    reactor->Finish(ToGrpc(valid));
    return reactor;
  }
  storage::EpisodeFilter filter = ToFilter(request->filter());
  OnReader(deps_, reactor, [=](storage::Store& store) -> absl::Status {
    DRC_ASSIGN_OR_RETURN(storage::Stats stats, store.GetStats(filter));
    for (const storage::InterventionStat& s : stats.intervention) {
      v1::InterventionStat* out = response->add_intervention();
      out->set_task(s.task);
      out->set_round(s.round);
      out->set_method(static_cast<v1::CorrectionMethod>(s.method));
      out->set_episodes(s.episodes);
      out->set_mean_rate(s.mean_rate);
      out->set_std_rate(s.std_rate);
    }
    for (const storage::SuccessStat& s : stats.success) {
      v1::SuccessStat* out = response->add_success();
      out->set_task(s.task);
      out->set_policy_version(s.policy_version);
      out->set_object(s.object);
      out->set_trials(s.trials);
      out->set_mean_score(s.mean_score);
      out->set_full_success_fraction(s.full_success_fraction);
    }
    return absl::OkStatus();
  });
  return reactor;
}

grpc::ServerWriteReactor<v1::StepBatch>* EpisodesService::ReadSteps(
    grpc::CallbackServerContext* context, const v1::ReadStepsRequest* request) {
  absl::Status check = deps_.tokens->Check(*context, kAnyRole).status();
  if (check.ok()) check = ValidateIds("episode_id", request->episode_ids(), 100000);
  if (check.ok() && request->batch_size() > 10000) {
    check = absl::InvalidArgumentError("batch_size exceeds 10000");
  }
  struct Cursor {
    std::vector<std::string> ids;
    size_t episode = 0;
    int64_t after_step = -1;
    uint64_t batch_seq = 0;
  };
  auto cursor = std::make_shared<Cursor>();
  cursor->ids.assign(request->episode_ids().begin(), request->episode_ids().end());
  int batch = static_cast<int>(request->batch_size() == 0 ? 512 : request->batch_size());
  bool images = request->include_images();
  return PagedWriter<v1::StepBatch>::Start(
      deps_, check,
      [cursor, batch, images](storage::Store& store, v1::StepBatch* out) -> absl::StatusOr<bool> {
        out->Clear();
        while (cursor->episode < cursor->ids.size() && out->steps_size() < batch) {
          const std::string& id = cursor->ids[cursor->episode];
          int wanted = batch - out->steps_size();
          DRC_ASSIGN_OR_RETURN(std::vector<storage::StepRow> rows,
                               store.ReadSteps(id, cursor->after_step, wanted, images));
          for (const storage::StepRow& row : rows) *out->add_steps() = ToProto(row);
          if (static_cast<int>(rows.size()) < wanted) {
            ++cursor->episode;  // this episode is exhausted
            cursor->after_step = -1;
          } else {
            cursor->after_step = rows.back().step_index;
          }
        }
        if (out->steps_size() == 0) return false;
        out->set_batch_seq(cursor->batch_seq++);
        return true;
      });
}

// --- Policies -------------------------------------------------------------------------------

grpc::ServerUnaryReactor* PoliciesService::ListPolicies(grpc::CallbackServerContext* context,
                                                        const v1::ListPoliciesRequest* request,
                                                        v1::ListPoliciesResponse* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  if (!Authorize(deps_, context, reactor, kAnyRole)) return reactor;
  if (request->task().size() > kMaxTextLength) {
    reactor->Finish(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "task too long"));
    return reactor;
  }
  std::string task = request->task();
  std::vector<v1::ArmRollout> rollout = deps_.hub->Rollout();
  OnReader(deps_, reactor, [=](storage::Store& store) -> absl::Status {
    DRC_ASSIGN_OR_RETURN(std::vector<storage::PolicyRow> rows, store.ListPolicies(task));
    for (const storage::PolicyRow& row : rows) {
      v1::PolicyInfo* info = response->add_policies();
      *info = ToProto(row);
      for (const v1::ArmRollout& r : rollout) {
        if (r.acked_version() == row.version) info->add_arms(r.arm_id());
      }
    }
    for (const v1::ArmRollout& r : rollout) *response->add_rollout() = r;
    return absl::OkStatus();
  });
  return reactor;
}

namespace {
// What a deploy or a rollback names: a version (optional for a rollback) and the arms.
struct RolloutTarget {
  std::string version;
  std::vector<std::string> arms;
};

absl::StatusOr<RolloutTarget> CheckRolloutTarget(
    const std::string& version, bool version_required,
    const google::protobuf::RepeatedPtrField<std::string>& arm_ids) {
  if (version_required || !version.empty()) {
    if (absl::Status valid = ValidateId("version", version); !valid.ok()) return valid;
  }
  for (const std::string& id : arm_ids) {
    if (absl::Status valid = ValidateArmId(id); !valid.ok()) return valid;
  }
  return RolloutTarget{version, {arm_ids.begin(), arm_ids.end()}};
}

// The stored version of the same task before the one `arm_ids` run now.
absl::StatusOr<std::string> VersionBefore(const ServiceDeps& deps, storage::Store& store,
                                          const std::vector<std::string>& arm_ids) {
  const std::string current = deps.hub->CurrentVersion(arm_ids, "");
  if (current.empty()) {
    return absl::FailedPreconditionError("those arms run no stored version to roll back from");
  }
  DRC_ASSIGN_OR_RETURN(storage::PolicyRow now, store.GetPolicy(current, false));
  DRC_ASSIGN_OR_RETURN(std::vector<storage::PolicyRow> all, store.ListPolicies(now.task));
  for (size_t i = 1; i < all.size(); ++i) {
    if (all[i].version == current) return all[i - 1].version;
  }
  return absl::FailedPreconditionError(
      absl::StrCat(current, " is the oldest stored version; nothing to roll back to"));
}

absl::Status DeployVersion(const ServiceDeps& deps, storage::Store& store,
                           const std::string& version, const std::vector<std::string>& arm_ids,
                           const std::string& actor, v1::DeployResponse* response) {
  DRC_ASSIGN_OR_RETURN(storage::PolicyRow policy, store.GetPolicy(version, true));
  DRC_ASSIGN_OR_RETURN(
      std::vector<std::string> started,
      deps.hub->Deploy(std::make_shared<const storage::PolicyRow>(std::move(policy)), arm_ids,
                       actor));
  for (const std::string& id : started) response->add_arm_ids(id);
  return absl::OkStatus();
}
}  // namespace

grpc::ServerUnaryReactor* PoliciesService::Deploy(grpc::CallbackServerContext* context,
                                                  const v1::DeployRequest* request,
                                                  v1::DeployResponse* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  std::optional<Caller> caller = Authorize(deps_, context, reactor, {Role::kOperator});
  if (!caller) return reactor;
  absl::StatusOr<RolloutTarget> target =
      CheckRolloutTarget(request->version(), /*version_required=*/true, request->arm_ids());
  if (!target.ok()) {
    reactor->Finish(ToGrpc(target.status()));
    return reactor;
  }
  const ServiceDeps& deps = deps_;
  OnReader(
      deps_, reactor,
      [&deps, target = *std::move(target), actor = caller->name, response](storage::Store& store) {
        return DeployVersion(deps, store, target.version, target.arms, actor, response);
      });
  return reactor;
}

grpc::ServerUnaryReactor* PoliciesService::Rollback(grpc::CallbackServerContext* context,
                                                    const v1::RollbackRequest* request,
                                                    v1::DeployResponse* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  std::optional<Caller> caller = Authorize(deps_, context, reactor, {Role::kOperator});
  if (!caller) return reactor;
  // No version: the one before what the arms run now.
  absl::StatusOr<RolloutTarget> checked =
      CheckRolloutTarget(request->version(), /*version_required=*/false, request->arm_ids());
  if (!checked.ok()) {
    reactor->Finish(ToGrpc(checked.status()));
    return reactor;
  }
  const ServiceDeps& deps = deps_;
  OnReader(
      deps_, reactor,
      [&deps, target = *std::move(checked), actor = caller->name,
       response](storage::Store& store) -> absl::Status {
        DRC_ASSIGN_OR_RETURN(std::string version,
                             target.version.empty() ? VersionBefore(deps, store, target.arms)
                                                    : absl::StatusOr<std::string>(target.version));
        return DeployVersion(deps, store, version, target.arms, actor + " (rollback)", response);
      });
  return reactor;
}

grpc::ServerWriteReactor<v1::ArtifactChunk>* PoliciesService::GetPolicyArtifact(
    grpc::CallbackServerContext* context, const v1::GetPolicyArtifactRequest* request) {
  absl::Status check = deps_.tokens->Check(*context, kAnyRole).status();
  if (check.ok()) check = ValidateId("version", request->version());
  struct State {
    std::string version;
    std::optional<storage::PolicyRow> policy;
    uint64_t offset = 0;
    bool done = false;
  };
  auto state = std::make_shared<State>();
  state->version = request->version();
  return PagedWriter<v1::ArtifactChunk>::Start(
      deps_, check, [state](storage::Store& store, v1::ArtifactChunk* out) -> absl::StatusOr<bool> {
        if (state->done) return false;
        if (!state->policy) {
          DRC_ASSIGN_OR_RETURN(storage::PolicyRow policy, store.GetPolicy(state->version, true));
          state->policy = std::move(policy);
        }
        const std::string& bytes = state->policy->artifact;
        size_t n = std::min<size_t>(limits::kArtifactChunkBytes, bytes.size() - state->offset);
        out->Clear();
        out->set_offset(state->offset);
        out->set_data(bytes.substr(state->offset, n));
        out->set_total_bytes(bytes.size());
        out->set_sha256_hex(state->policy->sha256_hex);
        state->offset += n;
        state->done = state->offset >= bytes.size();
        out->set_last(state->done);
        return true;
      });
}

namespace {

// ImportPolicy's stream. The caller is checked from the call's metadata before the first piece
// is read; the pieces go into one buffer that never holds more than
// limits::kMaxImportedArtifactBytes (or the size the first piece declares) and grows only with
// what has arrived (a declared size reserves nothing), and the whole
// artifact is checked and stored on the reader pool once the client has sent its last piece.
// gRPC owns the reactor (OnDone deletes it); Finish is called exactly once.
class ImportReactor final : public grpc::ServerReadReactor<v1::ImportPolicyRequest> {
 public:
  ImportReactor(const ServiceDeps& deps, grpc::CallbackServerContext* context,
                v1::PolicyInfo* response)
      : deps_(deps), context_(context), response_(response) {
    std::optional<Caller> caller = Authorize(deps_, context, this, {Role::kOperator});
    if (!caller) return;
    caller_name_ = caller->name;
    StartRead(&piece_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) {  // the client's last piece has come, or the call broke
      if (context_->IsCancelled()) {
        Finish(grpc::Status(grpc::StatusCode::CANCELLED, "the import was cancelled"));
      } else {
        Store();
      }
      return;
    }
    if (absl::Status appended = Append(); !appended.ok()) {
      Finish(ToGrpc(appended));
      return;
    }
    StartRead(&piece_);
  }

  void OnDone() override { delete this; }

 private:
  absl::Status Append() {
    if (first_piece_) {
      first_piece_ = false;
      if (piece_.source().size() > kMaxTextLength) {
        return absl::InvalidArgumentError("source too long");
      }
      source_ = piece_.source();
      declared_bytes_ = piece_.total_bytes();
      if (declared_bytes_ > limits::kMaxImportedArtifactBytes) {
        return absl::ResourceExhaustedError(absl::StrCat(
            "an artifact of ", declared_bytes_, " bytes is over this server's limit of ",
            limits::kMaxImportedArtifactBytes, " bytes (proto/limits.h)"));
      }
    } else if (!piece_.source().empty() || piece_.total_bytes() != 0) {
      return absl::InvalidArgumentError(
          "only an import's first piece names its source and total_bytes");
    }
    const size_t received = artifact_.size() + piece_.artifact().size();
    if (received > limits::kMaxImportedArtifactBytes) {
      return absl::ResourceExhaustedError(
          absl::StrCat("the artifact passed this server's limit of ",
                       limits::kMaxImportedArtifactBytes, " bytes (proto/limits.h)"));
    }
    if (declared_bytes_ > 0 && received > declared_bytes_) {
      return absl::InvalidArgumentError(absl::StrCat(
          "the pieces hold more than the ", declared_bytes_, " bytes the import declared"));
    }
    artifact_.append(piece_.artifact());
    return absl::OkStatus();
  }

  void Store() {
    if (artifact_.empty()) {
      Finish(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          "no artifact bytes (drc-console policies import builds them)"));
      return;
    }
    if (declared_bytes_ > 0 && artifact_.size() != declared_bytes_) {
      Finish(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          absl::StrCat("the import ended after ", artifact_.size(), " of the ",
                                       declared_bytes_, " bytes it declared")));
      return;
    }
    bool posted = deps_.readers->Post([this](storage::Store& store) {
      absl::StatusOr<storage::PolicyRow> row = deps_.training->StoreImported(
          artifact_, absl::StrCat(source_, " (", caller_name_, ")"), store);
      if (row.ok()) *response_ = ToProto(*row);
      Finish(ToGrpc(row.status()));
    });
    if (!posted) Finish(grpc::Status(grpc::StatusCode::UNAVAILABLE, "shutting down"));
  }

  const ServiceDeps& deps_;
  grpc::CallbackServerContext* context_;
  v1::PolicyInfo* response_;
  std::string caller_name_;
  v1::ImportPolicyRequest piece_;
  bool first_piece_ = true;
  std::string source_;
  uint64_t declared_bytes_ = 0;
  std::string artifact_;
};

}  // namespace

grpc::ServerReadReactor<v1::ImportPolicyRequest>* PoliciesService::ImportPolicy(
    grpc::CallbackServerContext* context, v1::PolicyInfo* response) {
  return new ImportReactor(deps_, context, response);
}

// --- Training -------------------------------------------------------------------------------

grpc::ServerUnaryReactor* TrainingService::TriggerTraining(
    grpc::CallbackServerContext* context, const v1::TriggerTrainingRequest* request,
    v1::TrainingJob* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  std::optional<Caller> caller = Authorize(deps_, context, reactor, {Role::kOperator});
  if (!caller) return reactor;
  if (!deps_.training->has_trainer()) {
    reactor->Finish(grpc::Status(
        grpc::StatusCode::FAILED_PRECONDITION,
        "no trainer is configured: start drc-server with --trainer HOST:PORT (drc-policy)"));
    return reactor;
  }
  v1::TriggerTrainingRequest copy = *request;
  TrainingManager* training = deps_.training;
  std::string trigger = absl::StrCat("manual (", caller->name, ")");
  OnReader(deps_, reactor, [=](storage::Store& store) -> absl::Status {
    DRC_ASSIGN_OR_RETURN(v1::TrainingJob job, training->Trigger(copy, trigger, store));
    *response = job;
    return absl::OkStatus();
  });
  return reactor;
}

grpc::ServerUnaryReactor* TrainingService::GetJob(grpc::CallbackServerContext* context,
                                                  const v1::GetJobRequest* request,
                                                  v1::TrainingJob* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  if (!Authorize(deps_, context, reactor, kAnyRole)) return reactor;
  absl::StatusOr<v1::TrainingJob> job = deps_.training->Get(request->job_id());
  if (job.ok()) *response = *job;
  reactor->Finish(ToGrpc(job.status()));
  return reactor;
}

grpc::ServerUnaryReactor* TrainingService::ListJobs(grpc::CallbackServerContext* context,
                                                    const v1::ListJobsRequest* request,
                                                    v1::ListJobsResponse* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  if (!Authorize(deps_, context, reactor, kAnyRole)) return reactor;
  for (v1::TrainingJob& job : deps_.training->List(request->state(), request->limit())) {
    *response->add_jobs() = std::move(job);
  }
  reactor->Finish(grpc::Status::OK);
  return reactor;
}

grpc::ServerUnaryReactor* TrainingService::CancelJob(grpc::CallbackServerContext* context,
                                                     const v1::GetJobRequest* request,
                                                     v1::TrainingJob* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  std::optional<Caller> caller = Authorize(deps_, context, reactor, {Role::kOperator});
  if (!caller) return reactor;
  absl::StatusOr<v1::TrainingJob> job = deps_.training->Cancel(request->job_id());
  if (job.ok()) *response = *job;
  reactor->Finish(ToGrpc(job.status()));
  return reactor;
}

namespace {

// Streams a job's state after every change (coalescing to the newest) until it has finished.
class JobWatcher final : public grpc::ServerWriteReactor<v1::TrainingJob> {
 public:
  JobWatcher(TrainingManager* training, const std::string& job_id, const absl::Status& check)
      : training_(training) {
    if (!check.ok()) {
      Finish(ToGrpc(check));
      return;
    }
    watch_id_ = training_->Watch(job_id, [this](const v1::TrainingJob& job) { Offer(job); });
    if (watch_id_ == 0) {
      finished_ = true;
      Finish(grpc::Status(grpc::StatusCode::NOT_FOUND, "no training job " + job_id));
    }
  }

  void OnWriteDone(bool ok) override {
    bool finish = false;
    {
      absl::MutexLock lock(&mu_);
      writing_ = false;
      if (!ok || (last_written_final_ && !pending_)) {
        finish = !finished_;
        finished_ = true;
      }
    }
    if (finish) {
      Finish(ok ? grpc::Status::OK : grpc::Status(grpc::StatusCode::CANCELLED, "client gone"));
      return;
    }
    Pump();
  }
  void OnCancel() override {
    bool finish = false;
    {
      absl::MutexLock lock(&mu_);
      finish = !finished_ && !writing_;
      if (finish) finished_ = true;
      cancelled_ = true;
    }
    if (finish) Finish(grpc::Status::CANCELLED);
  }
  void OnDone() override {
    if (watch_id_ != 0) training_->Unwatch(watch_id_);
    delete this;
  }

 private:
  void Offer(const v1::TrainingJob& job) {
    {
      absl::MutexLock lock(&mu_);
      if (finished_ || cancelled_) return;
      pending_ = job;
    }
    Pump();
  }
  void Pump() {
    {
      absl::MutexLock lock(&mu_);
      if (writing_ || !pending_ || finished_ || cancelled_) return;
      current_ = std::move(*pending_);
      pending_.reset();
      writing_ = true;
      last_written_final_ = current_.state() == v1::JOB_STATE_SUCCEEDED ||
                            current_.state() == v1::JOB_STATE_FAILED ||
                            current_.state() == v1::JOB_STATE_CANCELLED;
    }
    StartWrite(&current_);
  }

  TrainingManager* training_;
  uint64_t watch_id_ = 0;
  absl::Mutex mu_;
  std::optional<v1::TrainingJob> pending_ ABSL_GUARDED_BY(mu_);
  v1::TrainingJob current_;
  bool writing_ ABSL_GUARDED_BY(mu_) = false;
  bool finished_ ABSL_GUARDED_BY(mu_) = false;
  bool cancelled_ ABSL_GUARDED_BY(mu_) = false;
  bool last_written_final_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace

grpc::ServerWriteReactor<v1::TrainingJob>* TrainingService::WatchJob(
    grpc::CallbackServerContext* context, const v1::GetJobRequest* request) {
  absl::Status check = deps_.tokens->Check(*context, kAnyRole).status();
  return new JobWatcher(deps_.training, request->job_id(), check);
}

}  // namespace drc::server
