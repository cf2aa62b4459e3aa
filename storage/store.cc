#include "storage/store.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <tuple>
#include <utility>
#include <variant>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "common/sha256.h"
#include "common/stats.h"
#include "core/intervention.h"
#include "core/status_macros.h"
#include "nlohmann/json.hpp"
#include "storage/schema.h"
#include "storage/step_fields.h"

namespace drc::storage {
namespace {

// Binds parameters left to right.
class Binder {
 public:
  explicit Binder(sqlite3_stmt* stmt) : stmt_(stmt) {}
  Binder& Int(int64_t v) {
    sqlite3_bind_int64(stmt_, ++index_, v);
    return *this;
  }
  Binder& Real(double v) {
    sqlite3_bind_double(stmt_, ++index_, v);
    return *this;
  }
  // The string must outlive the statement's next step (SQLITE_STATIC).
  Binder& Text(const std::string& v) {
    sqlite3_bind_text(stmt_, ++index_, v.data(), static_cast<int>(v.size()), SQLITE_STATIC);
    return *this;
  }
  Binder& Blob(const void* data, size_t size) {
    sqlite3_bind_blob(stmt_, ++index_, size == 0 ? "" : data, static_cast<int>(size),
                      SQLITE_STATIC);
    return *this;
  }
  Binder& Null() {
    sqlite3_bind_null(stmt_, ++index_);
    return *this;
  }
  Binder& Pose(const PoseValue& p) {
    return Real(p.x_m).Real(p.y_m).Real(p.z_m).Real(p.qw).Real(p.qx).Real(p.qy).Real(p.qz);
  }
  Binder& Action(const ActionValue& a) { return Pose(a.pose).Real(a.gripper_opening); }
  // The remaining kinds of storage/step_fields.def.
  Binder& Bool(bool v) { return Int(v ? 1 : 0); }
  Binder& Enum(int v) { return Int(v); }
  Binder& Floats(const std::vector<float>& v) { return Blob(v.data(), v.size() * sizeof(float)); }
  Binder& Offset(const OffsetValue& o) {
    return Real(o.dx_m).Real(o.dy_m).Real(o.dz_m).Real(o.rx_rad).Real(o.ry_rad).Real(o.rz_rad);
  }
  Binder& SafetyFlags(uint32_t v) { return Int(v); }

 private:
  sqlite3_stmt* stmt_;
  int index_ = 0;
};

constexpr int kMethodDrc = 1;  // drc.v1.CORRECTION_METHOD_DRC

// Binds one step's columns, one call per line of storage/step_fields.def.
class StepBinder : public Binder {
 public:
  StepBinder(sqlite3_stmt* stmt, const StepRow& step) : Binder(stmt), step_(step) {}
  // The segment is the store's: computed from the step, whatever the caller set.
  Binder& Segment(int /*caller's*/) {
    return Int(static_cast<int>(
        core::ClassifyStep(step_.pedal_held, step_.method == kMethodDrc, step_.decay_factor)));
  }

 private:
  const StepRow& step_;
};

// Reads columns left to right.
class Reader {
 public:
  explicit Reader(sqlite3_stmt* stmt) : stmt_(stmt) {}
  int64_t Int() { return sqlite3_column_int64(stmt_, index_++); }
  double Real() { return sqlite3_column_double(stmt_, index_++); }
  std::string Text() {
    const unsigned char* text = sqlite3_column_text(stmt_, index_);
    int size = sqlite3_column_bytes(stmt_, index_++);
    return text == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(text), size);
  }
  std::string Blob() {
    const void* data = sqlite3_column_blob(stmt_, index_);
    int size = sqlite3_column_bytes(stmt_, index_++);
    return data == nullptr ? std::string() : std::string(static_cast<const char*>(data), size);
  }
  PoseValue Pose() {
    PoseValue p;
    p.x_m = Real();
    p.y_m = Real();
    p.z_m = Real();
    p.qw = Real();
    p.qx = Real();
    p.qy = Real();
    p.qz = Real();
    return p;
  }
  ActionValue Action() {
    ActionValue a;
    a.pose = Pose();
    a.gripper_opening = Real();
    return a;
  }
  // One reader per kind of storage/step_fields.def, into the StepRow member.
  template <typename T>
  void Int(T* out) {
    *out = static_cast<T>(Int());
  }
  void Real(double* out) { *out = Real(); }
  void Text(std::string* out) { *out = Text(); }
  void Bool(bool* out) { *out = Int() != 0; }
  void Enum(int* out) { Int(out); }
  void Floats(std::vector<float>* out) {
    const void* data = sqlite3_column_blob(stmt_, index_);
    size_t size = static_cast<size_t>(sqlite3_column_bytes(stmt_, index_++));
    out->resize(size / sizeof(float));
    if (!out->empty()) std::memcpy(out->data(), data, out->size() * sizeof(float));
  }
  void Pose(PoseValue* out) { *out = Pose(); }
  void Action(ActionValue* out) { *out = Action(); }
  void Offset(OffsetValue* out) {
    out->dx_m = Real();
    out->dy_m = Real();
    out->dz_m = Real();
    out->rx_rad = Real();
    out->ry_rad = Real();
    out->rz_rad = Real();
  }
  void SafetyFlags(uint32_t* out) { Int(out); }
  void Segment(int* out) { Int(out); }

 private:
  sqlite3_stmt* stmt_;
  int index_ = 0;
};

// Resets a statement on scope exit so that a finished read never keeps its read transaction
// (and its WAL snapshot) open.
class ResetOnExit {
 public:
  explicit ResetOnExit(sqlite3_stmt* stmt) : stmt_(stmt) {}
  ~ResetOnExit() { sqlite3_reset(stmt_); }
  ResetOnExit(const ResetOnExit&) = delete;
  ResetOnExit& operator=(const ResetOnExit&) = delete;

 private:
  sqlite3_stmt* stmt_;
};

using Param = std::variant<int64_t, double, std::string>;

void BindAll(sqlite3_stmt* stmt, const std::vector<Param>& params) {
  Binder b(stmt);
  for (const Param& p : params) {
    if (const auto* i = std::get_if<int64_t>(&p)) {
      b.Int(*i);
    } else if (const auto* d = std::get_if<double>(&p)) {
      b.Real(*d);
    } else {
      b.Text(std::get<std::string>(p));
    }
  }
}

// EpisodeRow::outcome_score: an operator's mark wins over the backend's score.
constexpr char kOutcomeScoreSql[] =
    "(CASE e.operator_outcome WHEN 'success' THEN 1.0 WHEN 'partial' THEN 0.5 "
    "WHEN 'failure' THEN 0.0 ELSE e.score END)";

// The WHERE clause (without the keyword; "1" when empty) for a filter over episodes `e`.
std::string FilterClause(const EpisodeFilter& f, std::vector<Param>* params) {
  std::vector<std::string> terms;
  if (!f.episode_ids.empty()) {
    std::vector<std::string> marks(f.episode_ids.size(), "?");
    terms.push_back(absl::StrCat("e.episode_id IN (", absl::StrJoin(marks, ","), ")"));
    for (const std::string& id : f.episode_ids) params->emplace_back(id);
  }
  auto text = [&](const char* column, const std::string& value) {
    if (value.empty()) return;
    terms.push_back(absl::StrCat("e.", column, " = ?"));
    params->emplace_back(value);
  };
  text("arm_id", f.arm_id);
  text("task", f.task);
  text("object", f.object);
  text("policy_version", f.policy_version);
  text("label", f.label);
  if (f.method != 0) {
    terms.push_back("e.method = ?");
    params->emplace_back(int64_t{f.method});
  }
  if (f.dataset_tag != 0) {
    terms.push_back("e.dataset_tag = ?");
    params->emplace_back(int64_t{f.dataset_tag});
  }
  if (f.round.has_value()) {
    terms.push_back("e.round = ?");
    params->emplace_back(int64_t{*f.round});
  }
  if (f.min_score.has_value()) {
    terms.push_back("e.ended = 1 AND e.score >= ?");
    params->emplace_back(*f.min_score);
  }
  if (f.max_score.has_value()) {
    terms.push_back("e.ended = 1 AND e.score <= ?");
    params->emplace_back(*f.max_score);
  }
  if (f.min_outcome_score.has_value()) {
    terms.push_back(absl::StrCat("e.ended = 1 AND ", kOutcomeScoreSql, " >= ?"));
    params->emplace_back(*f.min_outcome_score);
  }
  if (f.ended_only) terms.push_back("e.ended = 1");
  return terms.empty() ? "1" : absl::StrJoin(terms, " AND ");
}

// The columns ReadEpisode reads, in its order.
const std::string& EpisodeColumns() {
  static const std::string* columns = new std::string(absl::StrCat(
      "e.episode_id, e.arm_id, e.task, e.object, e.policy_version, e.method, e.decay_rate, "
      "e.dataset_tag, e.round, e.seed, e.label, e.start_ns, e.ended, e.score, e.outcome, e.end_ns, "
      "e.reported_step_count, e.reported_intervention_steps, "
      "(SELECT COUNT(*) FROM steps s WHERE s.episode_id = e.episode_id), "
      "(SELECT COALESCE(SUM(s.pedal), 0) FROM steps s WHERE s.episode_id = e.episode_id), "
      "e.operator_outcome, ",
      kOutcomeScoreSql,
      ", (SELECT COALESCE(SUM(s.segment = 2), 0) FROM steps s WHERE s.episode_id = e.episode_id), "
      "(SELECT COALESCE(SUM(s.segment = 3), 0) FROM steps s WHERE s.episode_id = e.episode_id), "
      "(SELECT COALESCE(SUM(s.segment = 4), 0) FROM steps s WHERE s.episode_id = e.episode_id), "
      "e.failure"));
  return *columns;
}

EpisodeRow ReadEpisode(sqlite3_stmt* stmt) {
  Reader r(stmt);
  EpisodeRow row;
  row.start.episode_id = r.Text();
  row.start.arm_id = r.Text();
  row.start.task = r.Text();
  row.start.object = r.Text();
  row.start.policy_version = r.Text();
  row.start.method = static_cast<int>(r.Int());
  row.start.decay_rate = r.Real();
  row.start.dataset_tag = static_cast<int>(r.Int());
  row.start.round = static_cast<int32_t>(r.Int());
  row.start.seed = static_cast<uint64_t>(r.Int());
  row.start.label = r.Text();
  row.start.start_ns = r.Int();
  row.ended = r.Int() != 0;
  row.score = r.Real();
  row.outcome = r.Text();
  row.end_ns = r.Int();
  row.reported_step_count = static_cast<uint32_t>(r.Int());
  row.reported_intervention_steps = static_cast<uint32_t>(r.Int());
  row.step_count = static_cast<uint32_t>(r.Int());
  row.intervention_steps = static_cast<uint32_t>(r.Int());
  row.operator_outcome = r.Text();
  row.outcome_score = r.Real();
  row.held_steps = static_cast<uint32_t>(r.Int());
  row.decaying_steps = static_cast<uint32_t>(r.Int());
  row.takeover_steps = static_cast<uint32_t>(r.Int());
  row.failure = r.Text();
  return row;
}

// A file write that reaches the disk before we return (fsync), so a committed row never names
// a file that a power cut lost.
absl::Status WriteFileDurably(const std::filesystem::path& path, const std::string& bytes) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return absl::UnavailableError(absl::StrCat("open ", path.string(), ": ", errno));
  size_t done = 0;
  while (done < bytes.size()) {
    ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      return absl::UnavailableError(absl::StrCat("write ", path.string(), ": ", errno));
    }
    done += static_cast<size_t>(n);
  }
  int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) return absl::UnavailableError(absl::StrCat("fsync ", path.string()));
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::unique_ptr<Store>> Store::Open(const StoreOptions& options) {
  if (options.path.empty()) return absl::InvalidArgumentError("store path is empty");
  if (options.images == ImageStorage::kFiles && options.image_dir.empty()) {
    return absl::InvalidArgumentError("image storage kFiles needs an image_dir");
  }
  sqlite3* db = nullptr;
  int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX;
  int rc = sqlite3_open_v2(options.path.c_str(), &db, flags, nullptr);
  if (rc != SQLITE_OK) {
    std::string message = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    sqlite3_close(db);
    return absl::UnavailableError(absl::StrCat("open ", options.path, ": ", message));
  }
  std::unique_ptr<Store> store(new Store(db, options));
  sqlite3_busy_timeout(db, options.busy_timeout_ms);
  if (options.path != ":memory:") {
    absl::Status s = store->Exec("PRAGMA journal_mode=WAL");
    if (!s.ok()) return s;
  }
  absl::Status s = store->Exec(options.synchronous_full ? "PRAGMA synchronous=FULL"
                                                        : "PRAGMA synchronous=NORMAL");
  if (!s.ok()) return s;
  s = store->Exec("PRAGMA foreign_keys=ON");
  if (!s.ok()) return s;
  s = store->Migrate();
  if (!s.ok()) return s;
  return store;
}

Store::Store(sqlite3* db, StoreOptions options) : db_(db), options_(std::move(options)) {}

Store::~Store() {
  for (auto& [sql, stmt] : statements_) sqlite3_finalize(stmt);
  sqlite3_close(db_);
}

absl::Status Store::SqlError(const std::string& what) const {
  int code = sqlite3_errcode(db_);
  std::string message = absl::StrCat(what, ": ", sqlite3_errmsg(db_));
  if (code == SQLITE_BUSY || code == SQLITE_LOCKED || code == SQLITE_IOERR || code == SQLITE_FULL ||
      code == SQLITE_CANTOPEN) {
    return absl::UnavailableError(message);
  }
  if (code == SQLITE_CONSTRAINT) return absl::AlreadyExistsError(message);
  return absl::InternalError(message);
}

absl::Status Store::Exec(const std::string& sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    std::string message = error != nullptr ? error : "unknown error";
    sqlite3_free(error);
    return absl::InternalError(absl::StrCat("sqlite: ", message, " in: ", sql.substr(0, 80)));
  }
  return absl::OkStatus();
}

absl::StatusOr<sqlite3_stmt*> Store::Prepare(const std::string& sql) {
  auto it = statements_.find(sql);
  if (it != statements_.end()) {
    sqlite3_reset(it->second);
    sqlite3_clear_bindings(it->second);
    return it->second;
  }
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v3(db_, sql.c_str(), static_cast<int>(sql.size()), SQLITE_PREPARE_PERSISTENT,
                         &stmt, nullptr) != SQLITE_OK) {
    return SqlError(absl::StrCat("prepare ", sql.substr(0, 60)));
  }
  statements_.emplace(sql, stmt);
  return stmt;
}

absl::Status Store::Migrate() {
  absl::Status s = Exec("CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL)");
  if (!s.ok()) return s;
  DRC_ASSIGN_OR_RETURN(int64_t rows, QueryInt("SELECT COUNT(*) FROM schema_version"));
  if (rows == 0) {
    s = Exec("INSERT INTO schema_version (version) VALUES (0)");
    if (!s.ok()) return s;
  }
  absl::StatusOr<int64_t> version = QueryInt("SELECT version FROM schema_version");
  if (!version.ok()) return version.status();
  const auto& migrations = Migrations();
  if (*version > static_cast<int64_t>(migrations.size())) {
    return absl::FailedPreconditionError(
        absl::StrCat(options_.path, " has schema version ", *version, " but this build knows only ",
                     migrations.size(), "; use a newer drc-server"));
  }
  for (int64_t v = *version; v < static_cast<int64_t>(migrations.size()); ++v) {
    s = Exec("BEGIN IMMEDIATE");
    if (!s.ok()) return s;
    s = Exec(migrations[v]);
    if (s.ok()) s = Exec(absl::StrCat("UPDATE schema_version SET version = ", v + 1));
    if (s.ok()) s = Exec("COMMIT");
    if (!s.ok()) {
      Rollback();
      return absl::InternalError(absl::StrCat("migration ", v, " -> ", v + 1, ": ", s.message()));
    }
  }
  schema_version_ = static_cast<int>(migrations.size());
  return absl::OkStatus();
}

absl::Status Store::Begin() { return Exec("BEGIN IMMEDIATE"); }
absl::Status Store::Commit() {
  if (sqlite3_exec(db_, "COMMIT", nullptr, nullptr, nullptr) != SQLITE_OK) {
    absl::Status s = SqlError("commit");
    Rollback();
    return s;
  }
  return absl::OkStatus();
}
void Store::Rollback() {
  if (!sqlite3_get_autocommit(db_)) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

absl::StatusOr<std::string> Store::WriteImageFile(const StepRow& step, const FrameValue& frame) {
  std::filesystem::path relative = std::filesystem::path(step.episode_id) /
                                   absl::StrCat(step.step_index, "_", frame.camera, ".jpg");
  std::filesystem::path full = std::filesystem::path(options_.image_dir) / relative;
  std::error_code ec;
  std::filesystem::create_directories(full.parent_path(), ec);
  if (ec) return absl::UnavailableError(absl::StrCat("mkdir ", full.parent_path().string()));
  absl::Status s = WriteFileDurably(full, frame.jpeg);
  if (!s.ok()) return s;
  return relative.string();
}

absl::Status Store::InsertOneStep(const StepRow& step) {
  static const std::string kSql = [] {
    std::vector<std::string> marks(StepColumns().size(), "?");
    return absl::StrCat("INSERT OR IGNORE INTO steps (", StepColumnList(), ") VALUES (",
                        absl::StrJoin(marks, ","), ")");
  }();
  DRC_ASSIGN_OR_RETURN(sqlite3_stmt * stmt, Prepare(kSql));
  ResetOnExit reset_stmt(stmt);
  StepBinder b(stmt, step);
#define DRC_STEP_FIELD(member, column, kind, unit, wire_get, wire_set) b.kind(step.member);
#include "storage/step_fields.def"
  if (sqlite3_step(stmt) != SQLITE_DONE) return SqlError("insert step");
  if (sqlite3_changes(db_) == 0) return absl::AlreadyExistsError("duplicate");
  for (const FrameValue& frame : step.frames) {
    DRC_ASSIGN_OR_RETURN(
        sqlite3_stmt * fs,
        Prepare("INSERT OR IGNORE INTO step_frames (episode_id, step_index, camera, width_px, "
                "height_px, jpeg, path) VALUES (?,?,?,?,?,?,?)"));
    Binder b(fs);
    b.Text(step.episode_id)
        .Int(step.step_index)
        .Text(frame.camera)
        .Int(frame.width_px)
        .Int(frame.height_px);
    std::string path;
    if (options_.images == ImageStorage::kBlob) {
      b.Blob(frame.jpeg.data(), frame.jpeg.size()).Null();
    } else {
      DRC_ASSIGN_OR_RETURN(std::string written, WriteImageFile(step, frame));
      path = written;
      b.Null().Text(path);
    }
    if (sqlite3_step(fs) != SQLITE_DONE) return SqlError("insert frame");
  }
  return absl::OkStatus();
}

absl::Status Store::StepCached(const std::string& sql) {
  DRC_ASSIGN_OR_RETURN(sqlite3_stmt * stmt, Prepare(sql));
  ResetOnExit reset_stmt(stmt);
  if (sqlite3_step(stmt) != SQLITE_DONE) return SqlError(sql);
  return absl::OkStatus();
}

absl::Status Store::InsertOneStepWhole(const StepRow& step) {
  // A step without frames is one INSERT, whole or not at all by itself.
  if (step.frames.empty()) return InsertOneStep(step);
  DRC_RETURN_IF_ERROR(StepCached("SAVEPOINT drc_step"));
  absl::Status s = InsertOneStep(step);
  if (!s.ok() && !absl::IsAlreadyExists(s)) {
    if (absl::Status undone = StepCached("ROLLBACK TO drc_step"); !undone.ok()) {
      // The row may be in without its frames: refuse the whole batch rather than say so.
      return absl::InternalError(absl::StrCat("cannot roll back a half-written step (", s.message(),
                                              "): ", undone.message()));
    }
  }
  DRC_RETURN_IF_ERROR(StepCached("RELEASE drc_step"));
  return s;
}

absl::Status Store::ClaimEpisode(const std::string& episode_id, const std::string& arm_id) {
  DRC_ASSIGN_OR_RETURN(
      sqlite3_stmt * claim,
      Prepare("INSERT OR IGNORE INTO episodes (episode_id, arm_id) VALUES (?, ?)"));
  ResetOnExit reset_claim(claim);
  Binder(claim).Text(episode_id).Text(arm_id);
  if (sqlite3_step(claim) != SQLITE_DONE) return SqlError("claim episode");
  DRC_ASSIGN_OR_RETURN(sqlite3_stmt * owner,
                       Prepare("SELECT arm_id FROM episodes WHERE episode_id = ?"));
  ResetOnExit reset_owner(owner);
  Binder(owner).Text(episode_id);
  if (sqlite3_step(owner) != SQLITE_ROW) return SqlError("episode owner");
  const unsigned char* text = sqlite3_column_text(owner, 0);
  const std::string owner_id = text ? reinterpret_cast<const char*>(text) : "";
  if (arm_id.empty() || owner_id.empty() || owner_id == arm_id) return absl::OkStatus();
  return absl::PermissionDeniedError(
      absl::StrCat("episode ", episode_id, " belongs to arm ", owner_id, ", not ", arm_id));
}

StepInsertResult Store::InsertSteps(const std::vector<StepRow>& steps) {
  StepInsertResult result;
  result.durable.reserve(steps.size());
  // The owner check per (episode, sender) of this batch (a batch is usually one episode's steps).
  std::map<std::pair<std::string, std::string>, absl::Status> owners;
  for (const StepRow& step : steps) {
    absl::Status s;
    if (!step.sender_arm_id.empty()) {
      auto [it, fresh] = owners.try_emplace({step.episode_id, step.sender_arm_id});
      if (fresh) it->second = ClaimEpisode(step.episode_id, step.sender_arm_id);
      s = it->second;
    }
    if (s.ok()) s = InsertOneStepWhole(step);
    StepKey key{step.episode_id, step.step_index};
    if (s.ok()) {
      ++result.inserted;
      result.durable.push_back(std::move(key));
    } else if (absl::IsAlreadyExists(s)) {
      ++result.duplicates;
      result.durable.push_back(std::move(key));
    } else if (absl::IsPermissionDenied(s) || absl::IsInvalidArgument(s)) {
      result.rejected.emplace_back(std::move(key), std::string(s.message()));
    } else {
      result.failed.emplace_back(std::move(key), std::string(s.message()));
    }
  }
  return result;
}

absl::StatusOr<bool> Store::StartEpisode(const EpisodeStartRow& e) {
  DRC_RETURN_IF_ERROR(ClaimEpisode(e.episode_id, e.arm_id));
  DRC_ASSIGN_OR_RETURN(
      sqlite3_stmt * stmt,
      Prepare(
          "INSERT INTO episodes (episode_id, arm_id, task, object, policy_version, method, "
          "decay_rate, "
          "dataset_tag, round, seed, label, start_ns, has_start) VALUES "
          "(?,?,?,?,?,?,?,?,?,?,?,?,1) "
          "ON CONFLICT (episode_id) DO UPDATE SET arm_id = excluded.arm_id, task = excluded.task, "
          "object = excluded.object, policy_version = excluded.policy_version, "
          "method = excluded.method, decay_rate = excluded.decay_rate, "
          "dataset_tag = excluded.dataset_tag, round = excluded.round, seed = excluded.seed, "
          "label = excluded.label, start_ns = excluded.start_ns, has_start = 1 "
          "WHERE episodes.has_start = 0"));
  ResetOnExit reset_stmt(stmt);
  Binder(stmt)
      .Text(e.episode_id)
      .Text(e.arm_id)
      .Text(e.task)
      .Text(e.object)
      .Text(e.policy_version)
      .Int(e.method)
      .Real(e.decay_rate)
      .Int(e.dataset_tag)
      .Int(e.round)
      .Int(static_cast<int64_t>(e.seed))
      .Text(e.label)
      .Int(e.start_ns);
  if (sqlite3_step(stmt) != SQLITE_DONE) return SqlError("start episode");
  return sqlite3_changes(db_) > 0;
}

absl::StatusOr<bool> Store::EndEpisode(const EpisodeEndRow& e, const std::string& arm_id) {
  DRC_RETURN_IF_ERROR(ClaimEpisode(e.episode_id, arm_id));
  DRC_ASSIGN_OR_RETURN(
      sqlite3_stmt * stmt,
      Prepare("UPDATE episodes SET ended = 1, score = ?, outcome = ?, end_ns = ?, "
              "reported_step_count = ?, reported_intervention_steps = ?, failure = ? "
              "WHERE episode_id = ? AND ended = 0"));
  ResetOnExit reset_stmt(stmt);
  Binder(stmt)
      .Real(e.score)
      .Text(e.outcome)
      .Int(e.end_ns)
      .Int(e.reported_step_count)
      .Int(e.reported_intervention_steps)
      .Text(e.failure)
      .Text(e.episode_id);
  if (sqlite3_step(stmt) != SQLITE_DONE) return SqlError("end episode");
  return sqlite3_changes(db_) > 0;
}

absl::StatusOr<std::vector<EpisodeRow>> Store::ListEpisodes(const EpisodeFilter& filter, int limit,
                                                            int offset) {
  std::vector<Param> params;
  std::string where = FilterClause(filter, &params);
  std::string sql = absl::StrCat("SELECT ", EpisodeColumns(), " FROM episodes e WHERE ", where,
                                 " ORDER BY e.start_ns DESC, e.episode_id DESC LIMIT ? OFFSET ?");
  params.emplace_back(int64_t{limit <= 0 ? -1 : limit});
  params.emplace_back(int64_t{offset < 0 ? 0 : offset});
  DRC_ASSIGN_OR_RETURN(sqlite3_stmt * stmt, Prepare(sql));
  ResetOnExit reset_stmt(stmt);
  BindAll(stmt, params);
  std::vector<EpisodeRow> rows;
  int rc;
  while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) rows.push_back(ReadEpisode(stmt));
  if (rc != SQLITE_DONE) return SqlError("list episodes");
  return rows;
}

absl::StatusOr<EpisodeRow> Store::GetEpisode(const std::string& episode_id) {
  EpisodeFilter filter;
  filter.episode_ids = {episode_id};
  DRC_ASSIGN_OR_RETURN(std::vector<EpisodeRow> rows, ListEpisodes(filter, 1, 0));
  if (rows.empty()) return absl::NotFoundError(absl::StrCat("no episode ", episode_id));
  return std::move(rows.front());
}

absl::StatusOr<EpisodeRow> Store::MarkEpisode(const std::string& episode_id,
                                              const std::string& operator_outcome) {
  if (!IsOperatorOutcome(operator_outcome)) {
    return absl::InvalidArgumentError(absl::StrCat("outcome '", operator_outcome.substr(0, 32),
                                                   "' is not success, partial or failure"));
  }
  DRC_ASSIGN_OR_RETURN(EpisodeRow episode, GetEpisode(episode_id));
  if (!episode.ended) {
    return absl::FailedPreconditionError(
        absl::StrCat("episode ", episode_id, " is still running; mark it once it has ended"));
  }
  DRC_ASSIGN_OR_RETURN(sqlite3_stmt * stmt,
                       Prepare("UPDATE episodes SET operator_outcome = ? WHERE episode_id = ?"));
  ResetOnExit reset_stmt(stmt);
  Binder(stmt).Text(operator_outcome).Text(episode_id);
  if (sqlite3_step(stmt) != SQLITE_DONE) return SqlError("mark episode");
  return GetEpisode(episode_id);
}

absl::StatusOr<std::vector<StepRow>> Store::ReadSteps(const std::string& episode_id,
                                                      int64_t after_step, int limit,
                                                      bool include_images) {
  static const std::string kSql = absl::StrCat(
      "SELECT ", StepColumnList(),
      " FROM steps WHERE episode_id = ? AND step_index > ? ORDER BY step_index LIMIT ?");
  DRC_ASSIGN_OR_RETURN(sqlite3_stmt * stmt, Prepare(kSql));
  ResetOnExit reset_stmt(stmt);
  Binder(stmt).Text(episode_id).Int(after_step).Int(limit <= 0 ? -1 : limit);
  std::vector<StepRow> rows;
  int rc;
  while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
    Reader r(stmt);
    StepRow s;
#define DRC_STEP_FIELD(member, column, kind, unit, wire_get, wire_set) r.kind(&s.member);
#include "storage/step_fields.def"
    rows.push_back(std::move(s));
  }
  if (rc != SQLITE_DONE) return SqlError("read steps");
  if (include_images && !rows.empty()) {
    DRC_ASSIGN_OR_RETURN(
        sqlite3_stmt * fs,
        Prepare("SELECT step_index, camera, width_px, height_px, jpeg, path FROM step_frames "
                "WHERE episode_id = ? AND step_index BETWEEN ? AND ? ORDER BY step_index, camera"));
    ResetOnExit reset_fs(fs);
    Binder(fs).Text(episode_id).Int(rows.front().step_index).Int(rows.back().step_index);
    size_t i = 0;
    while ((rc = sqlite3_step(fs)) == SQLITE_ROW) {
      Reader r(fs);
      uint32_t index = static_cast<uint32_t>(r.Int());
      while (i < rows.size() && rows[i].step_index < index) ++i;
      if (i == rows.size()) break;
      FrameValue frame;
      frame.camera = r.Text();
      frame.width_px = static_cast<uint32_t>(r.Int());
      frame.height_px = static_cast<uint32_t>(r.Int());
      frame.jpeg = r.Blob();
      std::string path = r.Text();
      if (!path.empty()) {
        std::FILE* f = std::fopen((std::filesystem::path(options_.image_dir) / path).c_str(), "rb");
        if (f == nullptr) return absl::DataLossError(absl::StrCat("missing image file ", path));
        char buffer[65536];
        size_t n;
        while ((n = std::fread(buffer, 1, sizeof(buffer), f)) > 0) frame.jpeg.append(buffer, n);
        std::fclose(f);
      }
      rows[i].frames.push_back(std::move(frame));
    }
    if (rc != SQLITE_DONE && rc != SQLITE_ROW) return SqlError("read frames");
  }
  return rows;
}

absl::StatusOr<Stats> Store::GetStats(const EpisodeFilter& filter) {
  DRC_ASSIGN_OR_RETURN(std::vector<EpisodeRow> rows, ListEpisodes(filter, 0, 0));
  // Groups in a deterministic order (std::map); per-episode values in arrival order.
  std::map<std::tuple<std::string, int32_t, int>, std::vector<double>> rates;
  std::map<std::tuple<std::string, std::string, std::string>, std::vector<double>> scores;
  for (const EpisodeRow& e : rows) {
    if (e.step_count > 0) {
      rates[{e.start.task, e.start.round, e.start.method}].push_back(e.intervention_rate());
    }
    if (e.ended) scores[{e.start.task, e.start.policy_version, e.start.object}].push_back(e.score);
  }
  Stats stats;
  for (const auto& [key, values] : rates) {
    InterventionStat s;
    std::tie(s.task, s.round, s.method) = key;
    s.episodes = static_cast<uint32_t>(values.size());
    const stats::MeanStd rate = stats::MeanAndSampleStd(values);
    s.mean_rate = rate.mean;
    s.std_rate = rate.std;
    stats.intervention.push_back(std::move(s));
  }
  for (const auto& [key, values] : scores) {
    SuccessStat s;
    std::tie(s.task, s.policy_version, s.object) = key;
    s.trials = static_cast<uint32_t>(values.size());
    double sum = 0;
    int full = 0;
    for (double v : values) {
      sum += v;
      if (v >= 1.0) ++full;
    }
    s.mean_score = sum / values.size();
    s.full_success_fraction = static_cast<double>(full) / values.size();
    stats.success.push_back(std::move(s));
  }
  return stats;
}

absl::StatusOr<std::vector<std::string>> Store::EpisodeIds(int dataset_tag, const std::string& task,
                                                           const std::string& object,
                                                           bool ended_only) {
  EpisodeFilter filter;
  filter.dataset_tag = dataset_tag;
  filter.task = task;
  filter.object = object;
  filter.ended_only = ended_only;
  DRC_ASSIGN_OR_RETURN(std::vector<EpisodeRow> rows, ListEpisodes(filter, 0, 0));
  std::vector<std::string> ids;
  for (auto it = rows.rbegin(); it != rows.rend(); ++it) ids.push_back(it->start.episode_id);
  return ids;
}

absl::StatusOr<std::vector<std::string>> Store::EndedTasks() {
  return TextColumn("SELECT DISTINCT task FROM episodes WHERE ended = 1 ORDER BY task",
                    "ended tasks");
}

absl::StatusOr<std::vector<std::string>> Store::TextColumn(const std::string& sql,
                                                           const std::string& what) {
  DRC_ASSIGN_OR_RETURN(sqlite3_stmt * stmt, Prepare(sql));
  ResetOnExit reset_stmt(stmt);
  std::vector<std::string> values;
  int rc;
  while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) values.push_back(Reader(stmt).Text());
  if (rc != SQLITE_DONE) return SqlError(what);
  return values;
}

absl::Status Store::PutPolicy(const PolicyRow& p) {
  if (p.version.empty()) return absl::InvalidArgumentError("policy version is empty");
  std::string digest = common::Sha256Hex(p.artifact);
  if (digest != p.sha256_hex) {
    return absl::InvalidArgumentError(absl::StrCat("policy ", p.version, ": sha256 ", digest,
                                                   " does not match the stated ", p.sha256_hex));
  }
  nlohmann::json metrics = nlohmann::json::object();
  for (const auto& [k, v] : p.metrics) metrics[k] = std::isfinite(v) ? nlohmann::json(v) : nullptr;
  std::string metrics_json = metrics.dump();
  DRC_ASSIGN_OR_RETURN(
      sqlite3_stmt * stmt,
      Prepare(
          "INSERT INTO policies (version, parent_version, training_job_id, sha256_hex, size_bytes, "
          "model, task, metrics_json, artifact, created_ns) VALUES (?,?,?,?,?,?,?,?,?,?)"));
  ResetOnExit reset_stmt(stmt);
  Binder(stmt)
      .Text(p.version)
      .Text(p.parent_version)
      .Text(p.training_job_id)
      .Text(p.sha256_hex)
      .Int(static_cast<int64_t>(p.artifact.size()))
      .Text(p.model)
      .Text(p.task)
      .Text(metrics_json)
      .Blob(p.artifact.data(), p.artifact.size())
      .Int(p.created_ns);
  if (sqlite3_step(stmt) != SQLITE_DONE) {
    if (sqlite3_errcode(db_) == SQLITE_CONSTRAINT) {
      return absl::AlreadyExistsError(absl::StrCat("policy ", p.version, " already exists"));
    }
    return SqlError("put policy");
  }
  return absl::OkStatus();
}

namespace {
PolicyRow ReadPolicy(sqlite3_stmt* stmt, bool with_artifact) {
  Reader r(stmt);
  PolicyRow p;
  p.version = r.Text();
  p.parent_version = r.Text();
  p.training_job_id = r.Text();
  p.sha256_hex = r.Text();
  p.size_bytes = static_cast<uint64_t>(r.Int());
  p.model = r.Text();
  p.task = r.Text();
  nlohmann::json metrics = nlohmann::json::parse(r.Text(), nullptr, false);
  if (metrics.is_object()) {
    for (const auto& [k, v] : metrics.items()) {
      p.metrics[k] = v.is_number() ? v.get<double>() : std::nan("");
    }
  }
  p.created_ns = r.Int();
  if (with_artifact) p.artifact = r.Blob();
  return p;
}
constexpr char kPolicyColumns[] =
    "version, parent_version, training_job_id, sha256_hex, size_bytes, model, task, "
    "metrics_json, created_ns";
}  // namespace

absl::StatusOr<PolicyRow> Store::GetPolicy(const std::string& version, bool with_artifact) {
  DRC_ASSIGN_OR_RETURN(
      sqlite3_stmt * stmt,
      Prepare(absl::StrCat("SELECT ", kPolicyColumns, with_artifact ? ", artifact" : "",
                           " FROM policies WHERE version = ?")));
  ResetOnExit reset_stmt(stmt);
  Binder(stmt).Text(version);
  int rc = sqlite3_step(stmt);
  if (rc == SQLITE_DONE) return absl::NotFoundError(absl::StrCat("no policy version ", version));
  if (rc != SQLITE_ROW) return SqlError("get policy");
  return ReadPolicy(stmt, with_artifact);
}

absl::StatusOr<std::vector<PolicyRow>> Store::ListPolicies(const std::string& task) {
  DRC_ASSIGN_OR_RETURN(
      sqlite3_stmt * stmt,
      Prepare(
          absl::StrCat("SELECT ", kPolicyColumns,
                       " FROM policies WHERE ? = '' OR task = ? ORDER BY created_ns, version")));
  ResetOnExit reset_stmt(stmt);
  Binder(stmt).Text(task).Text(task);
  std::vector<PolicyRow> rows;
  int rc;
  while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) rows.push_back(ReadPolicy(stmt, false));
  if (rc != SQLITE_DONE) return SqlError("list policies");
  return rows;
}

absl::StatusOr<int> Store::MaxPolicyNumber() {
  DRC_ASSIGN_OR_RETURN(
      int64_t n,
      QueryInt("SELECT COALESCE(MAX(CAST(substr(version, 2) AS INTEGER)), 0) FROM policies "
               "WHERE version GLOB 'v[0-9]*'"));
  return static_cast<int>(n);
}

absl::Status Store::PutJob(const JobRow& j) {
  DRC_ASSIGN_OR_RETURN(
      sqlite3_stmt * stmt,
      Prepare("INSERT OR REPLACE INTO training_jobs (job_id, state, trigger, task, "
              "base_policy_version, "
              "deploy_on_success, dataset_json, config_json, epoch, total_epochs, loss, eta_s, "
              "result_policy_version, error, created_ns, started_ns, finished_ns) "
              "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)"));
  ResetOnExit reset_stmt(stmt);
  Binder(stmt)
      .Text(j.job_id)
      .Int(j.state)
      .Text(j.trigger)
      .Text(j.task)
      .Text(j.base_policy_version)
      .Int(j.deploy_on_success ? 1 : 0)
      .Text(j.dataset_json)
      .Text(j.config_json)
      .Int(j.epoch)
      .Int(j.total_epochs)
      .Real(j.loss)
      .Real(j.eta_s)
      .Text(j.result_policy_version)
      .Text(j.error)
      .Int(j.created_ns)
      .Int(j.started_ns)
      .Int(j.finished_ns);
  if (sqlite3_step(stmt) != SQLITE_DONE) return SqlError("put job");
  return absl::OkStatus();
}

namespace {
constexpr char kJobColumns[] =
    "job_id, state, trigger, task, base_policy_version, deploy_on_success, dataset_json, "
    "config_json, epoch, total_epochs, loss, eta_s, result_policy_version, error, created_ns, "
    "started_ns, finished_ns";
JobRow ReadJob(sqlite3_stmt* stmt) {
  Reader r(stmt);
  JobRow j;
  j.job_id = r.Text();
  j.state = static_cast<int>(r.Int());
  j.trigger = r.Text();
  j.task = r.Text();
  j.base_policy_version = r.Text();
  j.deploy_on_success = r.Int() != 0;
  j.dataset_json = r.Text();
  j.config_json = r.Text();
  j.epoch = static_cast<uint32_t>(r.Int());
  j.total_epochs = static_cast<uint32_t>(r.Int());
  j.loss = r.Real();
  j.eta_s = r.Real();
  j.result_policy_version = r.Text();
  j.error = r.Text();
  j.created_ns = r.Int();
  j.started_ns = r.Int();
  j.finished_ns = r.Int();
  return j;
}
}  // namespace

absl::StatusOr<JobRow> Store::GetJob(const std::string& job_id) {
  DRC_ASSIGN_OR_RETURN(
      sqlite3_stmt * stmt,
      Prepare(absl::StrCat("SELECT ", kJobColumns, " FROM training_jobs WHERE job_id = ?")));
  ResetOnExit reset_stmt(stmt);
  Binder(stmt).Text(job_id);
  int rc = sqlite3_step(stmt);
  if (rc == SQLITE_DONE) return absl::NotFoundError(absl::StrCat("no training job ", job_id));
  if (rc != SQLITE_ROW) return SqlError("get job");
  return ReadJob(stmt);
}

absl::StatusOr<std::vector<JobRow>> Store::ListJobs(int state, int limit) {
  DRC_ASSIGN_OR_RETURN(
      sqlite3_stmt * stmt,
      Prepare(absl::StrCat(
          "SELECT ", kJobColumns,
          " FROM training_jobs WHERE ? = 0 OR state = ? ORDER BY created_ns DESC, job_id DESC "
          "LIMIT ?")));
  ResetOnExit reset_stmt(stmt);
  Binder(stmt).Int(state).Int(state).Int(limit <= 0 ? -1 : limit);
  std::vector<JobRow> rows;
  int rc;
  while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) rows.push_back(ReadJob(stmt));
  if (rc != SQLITE_DONE) return SqlError("list jobs");
  return rows;
}

absl::Status Store::PutArm(const ArmRow& a) {
  DRC_ASSIGN_OR_RETURN(
      sqlite3_stmt * stmt,
      Prepare(
          "INSERT INTO arms (arm_id, backend, task, object, capabilities, boot_id, first_seen_ns, "
          "last_seen_ns, method, decay_rate, motion_scale) VALUES (?,?,?,?,?,?,?,?,?,?,?) "
          "ON CONFLICT (arm_id) DO UPDATE SET backend = excluded.backend, task = excluded.task, "
          "object = excluded.object, capabilities = excluded.capabilities, "
          "boot_id = excluded.boot_id, last_seen_ns = excluded.last_seen_ns, "
          "method = excluded.method, decay_rate = excluded.decay_rate, "
          "motion_scale = excluded.motion_scale"));
  ResetOnExit reset_stmt(stmt);
  std::string caps = absl::StrJoin(a.capabilities, ",");
  Binder(stmt)
      .Text(a.arm_id)
      .Text(a.backend)
      .Text(a.task)
      .Text(a.object)
      .Text(caps)
      .Int(static_cast<int64_t>(a.boot_id))
      .Int(a.first_seen_ns)
      .Int(a.last_seen_ns)
      .Int(a.method)
      .Real(a.decay_rate)
      .Real(a.motion_scale);
  if (sqlite3_step(stmt) != SQLITE_DONE) return SqlError("put arm");
  return absl::OkStatus();
}

absl::StatusOr<std::vector<ArmRow>> Store::ListArms() {
  DRC_ASSIGN_OR_RETURN(sqlite3_stmt * stmt,
                       Prepare("SELECT arm_id, backend, task, object, capabilities, boot_id, "
                               "first_seen_ns, last_seen_ns, "
                               "method, decay_rate, motion_scale FROM arms ORDER BY arm_id"));
  ResetOnExit reset_stmt(stmt);
  std::vector<ArmRow> rows;
  int rc;
  while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
    Reader r(stmt);
    ArmRow a;
    a.arm_id = r.Text();
    a.backend = r.Text();
    a.task = r.Text();
    a.object = r.Text();
    std::string caps = r.Text();
    if (!caps.empty()) a.capabilities = absl::StrSplit(caps, ',');
    a.boot_id = static_cast<uint64_t>(r.Int());
    a.first_seen_ns = r.Int();
    a.last_seen_ns = r.Int();
    a.method = static_cast<int>(r.Int());
    a.decay_rate = r.Real();
    a.motion_scale = r.Real();
    rows.push_back(std::move(a));
  }
  if (rc != SQLITE_DONE) return SqlError("list arms");
  return rows;
}

absl::Status Store::PutRollout(const RolloutRow& r) {
  DRC_ASSIGN_OR_RETURN(
      sqlite3_stmt * stmt,
      Prepare("INSERT OR REPLACE INTO arm_rollout (arm_id, desired_version, acked_version, "
              "pending_version, error, updated_ns) VALUES (?,?,?,?,?,?)"));
  ResetOnExit reset_stmt(stmt);
  Binder(stmt)
      .Text(r.arm_id)
      .Text(r.desired_version)
      .Text(r.acked_version)
      .Text(r.pending_version)
      .Text(r.error)
      .Int(r.updated_ns);
  if (sqlite3_step(stmt) != SQLITE_DONE) return SqlError("put rollout");
  return absl::OkStatus();
}

absl::StatusOr<std::vector<RolloutRow>> Store::ListRollout() {
  DRC_ASSIGN_OR_RETURN(
      sqlite3_stmt * stmt,
      Prepare("SELECT arm_id, desired_version, acked_version, pending_version, error, updated_ns "
              "FROM arm_rollout ORDER BY arm_id"));
  ResetOnExit reset_stmt(stmt);
  std::vector<RolloutRow> rows;
  int rc;
  while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
    Reader r(stmt);
    RolloutRow row;
    row.arm_id = r.Text();
    row.desired_version = r.Text();
    row.acked_version = r.Text();
    row.pending_version = r.Text();
    row.error = r.Text();
    row.updated_ns = r.Int();
    rows.push_back(std::move(row));
  }
  if (rc != SQLITE_DONE) return SqlError("list rollout");
  return rows;
}

absl::Status Store::AppendAudit(const AuditRow& a) {
  DRC_ASSIGN_OR_RETURN(
      sqlite3_stmt * stmt,
      Prepare(
          "INSERT INTO audit_log (stamp_ns, actor, arm_id, action, detail) VALUES (?,?,?,?,?)"));
  ResetOnExit reset_stmt(stmt);
  Binder(stmt).Int(a.stamp_ns).Text(a.actor).Text(a.arm_id).Text(a.action).Text(a.detail);
  if (sqlite3_step(stmt) != SQLITE_DONE) return SqlError("append audit");
  return absl::OkStatus();
}

absl::StatusOr<std::vector<AuditRow>> Store::ListAudit(const std::string& arm_id, int limit) {
  DRC_ASSIGN_OR_RETURN(sqlite3_stmt * stmt,
                       Prepare("SELECT id, stamp_ns, actor, arm_id, action, detail FROM audit_log "
                               "WHERE ? = '' OR arm_id = ? ORDER BY id DESC LIMIT ?"));
  ResetOnExit reset_stmt(stmt);
  Binder(stmt).Text(arm_id).Text(arm_id).Int(limit <= 0 ? -1 : limit);
  std::vector<AuditRow> rows;
  int rc;
  while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
    Reader r(stmt);
    AuditRow row;
    row.id = r.Int();
    row.stamp_ns = r.Int();
    row.actor = r.Text();
    row.arm_id = r.Text();
    row.action = r.Text();
    row.detail = r.Text();
    rows.push_back(std::move(row));
  }
  if (rc != SQLITE_DONE) return SqlError("list audit");
  return rows;
}

absl::Status Store::PutMeta(const std::string& key, const std::string& value) {
  DRC_ASSIGN_OR_RETURN(sqlite3_stmt * stmt,
                       Prepare("INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)"));
  ResetOnExit reset_stmt(stmt);
  Binder(stmt).Text(key).Text(value);
  if (sqlite3_step(stmt) != SQLITE_DONE) return SqlError("put meta");
  return absl::OkStatus();
}

absl::StatusOr<std::string> Store::GetMeta(const std::string& key, const std::string& fallback) {
  DRC_ASSIGN_OR_RETURN(sqlite3_stmt * stmt, Prepare("SELECT value FROM meta WHERE key = ?"));
  ResetOnExit reset_stmt(stmt);
  Binder(stmt).Text(key);
  int rc = sqlite3_step(stmt);
  if (rc == SQLITE_DONE) return fallback;
  if (rc != SQLITE_ROW) return SqlError("get meta");
  return Reader(stmt).Text();
}

absl::StatusOr<std::string> Store::IntegrityCheck() {
  DRC_ASSIGN_OR_RETURN(std::vector<std::string> lines,
                       TextColumn("PRAGMA integrity_check", "integrity_check"));
  return absl::StrJoin(lines, "\n");
}

absl::StatusOr<int64_t> Store::SizeBytes() {
  DRC_ASSIGN_OR_RETURN(int64_t pages, QueryInt("PRAGMA page_count"));
  DRC_ASSIGN_OR_RETURN(int64_t size, QueryInt("PRAGMA page_size"));
  return pages * size;
}

int64_t Store::ProcessMemoryBytes() { return sqlite3_memory_used(); }

absl::StatusOr<int64_t> Store::QueryInt(const std::string& sql) {
  DRC_ASSIGN_OR_RETURN(sqlite3_stmt * stmt, Prepare(sql));
  ResetOnExit reset_stmt(stmt);
  int rc = sqlite3_step(stmt);
  if (rc != SQLITE_ROW) return SqlError(absl::StrCat("query ", sql));
  int64_t value = sqlite3_column_int64(stmt, 0);
  sqlite3_reset(stmt);
  return value;
}

}  // namespace drc::storage
