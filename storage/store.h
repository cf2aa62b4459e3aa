#ifndef DRC_STORAGE_STORE_H_
#define DRC_STORAGE_STORE_H_

// The SQLite episode store: schema, migrations, writes and queries over one connection.
//
// Thread-safety: a Store is one SQLite connection and is not thread-safe; give each thread its
// own Store on the same file (WAL mode lets readers run beside the single writer). Writes from
// many producers go through storage::Writer, which owns one Store and groups them into
// transactions.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "storage/types.h"

struct sqlite3;
struct sqlite3_stmt;

namespace drc::storage {

// Where camera frames go.
enum class ImageStorage {
  // JPEG bytes in the step_frames table.
  kBlob,
  // JPEG files under StoreOptions::image_dir (<dir>/<episode>/<step>_<camera>.jpg), fsynced
  // before the transaction that names them commits; step_frames holds the relative path.
  kFiles,
};

struct StoreOptions {
  // A file path, or ":memory:" for a private in-memory database (tests).
  std::string path;
  ImageStorage images = ImageStorage::kBlob;
  std::string image_dir;
  // synchronous=FULL: a committed transaction survives a power cut. Only benchmarks that
  // measure the cost turn it off.
  bool synchronous_full = true;
  // Milliseconds a connection waits for a lock held by another connection.
  int busy_timeout_ms = 5000;
};

// The schema version this build writes; Open migrates older files up to it.
inline constexpr int kSchemaVersion = 5;

class Store {
 public:
  // Opens (creating if needed) the database, sets WAL mode and applies migrations.
  // Errors: INTERNAL/UNAVAILABLE for SQLite failures, FAILED_PRECONDITION for a file written by
  // a newer schema than this build knows.
  static absl::StatusOr<std::unique_ptr<Store>> Open(const StoreOptions& options);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  int schema_version() const { return schema_version_; }

  // Explicit transactions for batching (BEGIN IMMEDIATE / COMMIT / ROLLBACK). Writes outside a
  // transaction commit one statement at a time.
  absl::Status Begin();
  absl::Status Commit();
  void Rollback();

  // Steps: INSERT OR IGNORE on (episode_id, step_index). A step is stored whole or not at all:
  // its row and its camera frames go in under one savepoint, so a frame that fails to store
  // takes the row with it (the arm's resend then inserts it, not a duplicate). A step that
  // fails is listed in `failed` when a resend may succeed (I/O, a full disk) and in `rejected`
  // when it never will (PERMISSION_DENIED or INVALID_ARGUMENT); the others are kept. Image
  // files written for a rolled back step stay on disk unreferenced (the next attempt
  // overwrites them).
  // Ownership: an episode belongs to the arm that first named it (its start, its first step or
  // its end); a step whose sender_arm_id is another arm's is rejected, and a step for an
  // episode the store has never seen makes a bare episode row owned by its sender.
  StepInsertResult InsertSteps(const std::vector<StepRow>& steps);

  // Episodes: the first start for an id wins; later ones are ignored. Returns whether the row
  // was inserted now; PERMISSION_DENIED when the id belongs to another arm.
  absl::StatusOr<bool> StartEpisode(const EpisodeStartRow& start);
  // The first end for an id wins. When no start was stored (a lost event), a bare row is created
  // so the end is kept. Returns whether the end was applied now (false for a repeat);
  // PERMISSION_DENIED when the id belongs to another arm.
  absl::StatusOr<bool> EndEpisode(const EpisodeEndRow& end, const std::string& arm_id);

  // Newest first (by start time, then id). `offset` skips rows for paging.
  absl::StatusOr<std::vector<EpisodeRow>> ListEpisodes(const EpisodeFilter& filter, int limit,
                                                       int offset);
  // NOT_FOUND for an unknown id.
  absl::StatusOr<EpisodeRow> GetEpisode(const std::string& episode_id);
  // Sets (or, with "", clears) the operator's mark of an ended episode and returns the episode.
  // INVALID_ARGUMENT for a mark that is not success, partial or failure; NOT_FOUND for an
  // unknown id; FAILED_PRECONDITION while the episode runs.
  absl::StatusOr<EpisodeRow> MarkEpisode(const std::string& episode_id,
                                         const std::string& operator_outcome);
  // Steps of one episode with index > after_step (-1 for all), ascending, at most `limit`.
  absl::StatusOr<std::vector<StepRow>> ReadSteps(const std::string& episode_id, int64_t after_step,
                                                 int limit, bool include_images);
  // Intervention rate per (task, round, method) over episodes with stored steps; success per
  // (task, policy version, object) over ended episodes.
  absl::StatusOr<Stats> GetStats(const EpisodeFilter& filter);
  // Ended episodes of a dataset tag and task (object "" = any) in start order; for datasets.
  absl::StatusOr<std::vector<std::string>> EpisodeIds(int dataset_tag, const std::string& task,
                                                      const std::string& object, bool ended_only);
  // The tasks of the ended episodes, sorted: what a training request can name.
  absl::StatusOr<std::vector<std::string>> EndedTasks();

  // Policies. PutPolicy checks that sha256_hex matches the artifact (INVALID_ARGUMENT if not)
  // and refuses an existing version (ALREADY_EXISTS).
  absl::Status PutPolicy(const PolicyRow& policy);
  absl::StatusOr<PolicyRow> GetPolicy(const std::string& version, bool with_artifact);
  // Oldest first; task "" = all.
  absl::StatusOr<std::vector<PolicyRow>> ListPolicies(const std::string& task);
  // The version number n of the newest "v<n>" version (0 when there is none).
  absl::StatusOr<int> MaxPolicyNumber();

  // Training jobs (upsert by job_id).
  absl::Status PutJob(const JobRow& job);
  absl::StatusOr<JobRow> GetJob(const std::string& job_id);
  // Newest first; state 0 = all; limit 0 = all.
  absl::StatusOr<std::vector<JobRow>> ListJobs(int state, int limit);

  // Arms (upsert by arm_id).
  absl::Status PutArm(const ArmRow& arm);
  absl::StatusOr<std::vector<ArmRow>> ListArms();

  absl::Status PutRollout(const RolloutRow& rollout);
  absl::StatusOr<std::vector<RolloutRow>> ListRollout();

  absl::Status AppendAudit(const AuditRow& row);
  // Newest first; arm "" = all.
  absl::StatusOr<std::vector<AuditRow>> ListAudit(const std::string& arm_id, int limit);

  // A small key/value table for server bookkeeping (e.g. auto-trigger watermarks).
  absl::Status PutMeta(const std::string& key, const std::string& value);
  absl::StatusOr<std::string> GetMeta(const std::string& key, const std::string& fallback);

  // "ok" when PRAGMA integrity_check finds nothing, else its report.
  absl::StatusOr<std::string> IntegrityCheck();
  // Pages in use times page size (the main file; the WAL is not counted).
  absl::StatusOr<int64_t> SizeBytes();

  // Bytes SQLite's allocator holds now for every connection of this process together (page
  // caches, prepared statements, schemas): sqlite3_memory_used.
  static int64_t ProcessMemoryBytes();

  // Runs a read-only statement returning one integer (tests and tools).
  absl::StatusOr<int64_t> QueryInt(const std::string& sql);

 private:
  Store(sqlite3* db, StoreOptions options);
  absl::Status Exec(const std::string& sql);
  absl::Status Migrate();
  // The cached prepared statement for `sql`, reset and with bindings cleared.
  absl::StatusOr<sqlite3_stmt*> Prepare(const std::string& sql);
  absl::Status SqlError(const std::string& what) const;
  absl::Status InsertOneStep(const StepRow& step);
  // InsertOneStep under a savepoint, rolled back unless it stored the step (or found it there).
  absl::Status InsertOneStepWhole(const StepRow& step);
  // Records `arm_id` as the owner of an episode the store has not seen; PERMISSION_DENIED when
  // the episode belongs to another arm (an empty `arm_id` or owner is not checked).
  absl::Status ClaimEpisode(const std::string& episode_id, const std::string& arm_id);
  // Runs a cached statement that returns no rows.
  absl::Status StepCached(const std::string& sql);
  // The first column of every row a cached statement returns, as text; `what` names it in an
  // error.
  absl::StatusOr<std::vector<std::string>> TextColumn(const std::string& sql,
                                                      const std::string& what);
  absl::StatusOr<std::string> WriteImageFile(const StepRow& step, const FrameValue& frame);

  sqlite3* db_;
  StoreOptions options_;
  int schema_version_ = 0;
  std::map<std::string, sqlite3_stmt*> statements_;
};

}  // namespace drc::storage

#endif  // DRC_STORAGE_STORE_H_
