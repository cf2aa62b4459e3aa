#include "arm_agent/spool.h"

#include <sqlite3.h>

#include <chrono>
#include <utility>

#include "core/status_macros.h"

namespace drc::arm {
namespace {

// Row kinds; step_index is the step's index for steps and 0 for events.
constexpr int kKindStep = 0;
constexpr int kKindEpisodeStart = 1;
constexpr int kKindEpisodeEnd = 2;

// The quarantine tables came later without a new version: they are only added (CREATE TABLE IF
// NOT EXISTS upgrades a version-1 file in place) and an older drc-arm ignores them, so a
// rolled-back arm still opens its spool.
constexpr int kSchemaVersion = 1;

int64_t SystemNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Binds a string the statement reads before `text` goes away (every caller steps at once).
void BindText(sqlite3_stmt* statement, int index, const std::string& text) {
  sqlite3_bind_text(statement, index, text.data(), static_cast<int>(text.size()), SQLITE_STATIC);
}

absl::Status SqliteError(sqlite3* db, const std::string& what) {
  return absl::UnavailableError("spool: " + what + ": " + sqlite3_errmsg(db));
}

// Resets a statement when it goes out of scope, so it can be reused.
class StatementReset {
 public:
  explicit StatementReset(sqlite3_stmt* statement) : statement_(statement) {}
  ~StatementReset() {
    sqlite3_reset(statement_);
    sqlite3_clear_bindings(statement_);
  }

 private:
  sqlite3_stmt* statement_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<Spool>> Spool::Open(const std::string& path) {
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(
      path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    absl::Status status = absl::UnavailableError(
        "spool: cannot open '" + path + "': " + (db ? sqlite3_errmsg(db) : "out of memory"));
    sqlite3_close(db);
    return status;
  }
  std::unique_ptr<Spool> spool(new Spool(db));
  sqlite3_busy_timeout(db, 2000);
  // WAL keeps appends cheap; FULL makes every committed step survive a power cut on the arm.
  DRC_RETURN_IF_ERROR(spool->Exec("PRAGMA journal_mode=WAL"));
  DRC_RETURN_IF_ERROR(spool->Exec("PRAGMA synchronous=FULL"));
  DRC_RETURN_IF_ERROR(spool->Exec(
      "CREATE TABLE IF NOT EXISTS spool_meta (key TEXT PRIMARY KEY, value INTEGER NOT NULL);"
      "CREATE TABLE IF NOT EXISTS open_episode (slot INTEGER PRIMARY KEY CHECK (slot = 0),"
      "  episode_id TEXT NOT NULL);"
      "CREATE TABLE IF NOT EXISTS pending ("
      "  sequence INTEGER PRIMARY KEY AUTOINCREMENT,"
      "  kind INTEGER NOT NULL,"
      "  episode_id TEXT NOT NULL,"
      "  step_index INTEGER NOT NULL,"
      "  payload BLOB NOT NULL,"
      "  UNIQUE (episode_id, kind, step_index));"
      "CREATE TABLE IF NOT EXISTS quarantine ("
      "  episode_id TEXT NOT NULL,"
      "  step_index INTEGER NOT NULL,"
      "  reason TEXT NOT NULL,"
      "  payload BLOB NOT NULL,"
      "  quarantined_unix_ns INTEGER NOT NULL,"
      "  PRIMARY KEY (episode_id, step_index));"
      "CREATE TABLE IF NOT EXISTS quarantined_events ("
      "  episode_id TEXT NOT NULL,"
      "  kind INTEGER NOT NULL,"
      "  reason TEXT NOT NULL,"
      "  payload BLOB NOT NULL,"
      "  quarantined_unix_ns INTEGER NOT NULL,"
      "  PRIMARY KEY (episode_id, kind));"));
  DRC_RETURN_IF_ERROR(spool->Exec(("INSERT OR IGNORE INTO spool_meta VALUES ('schema_version', " +
                                   std::to_string(kSchemaVersion) + ")")
                                      .c_str()));
  sqlite3_stmt* version = nullptr;
  if (sqlite3_prepare_v2(db, "SELECT value FROM spool_meta WHERE key='schema_version'", -1,
                         &version, nullptr) != SQLITE_OK) {
    return SqliteError(db, "reading schema version");
  }
  const bool ok =
      sqlite3_step(version) == SQLITE_ROW && sqlite3_column_int(version, 0) == kSchemaVersion;
  sqlite3_finalize(version);
  if (!ok) return absl::DataLossError("spool: '" + path + "' has an unknown schema version");
  DRC_RETURN_IF_ERROR(spool->Prepare());
  return spool;
}

Spool::~Spool() {
  for (sqlite3_stmt* s :
       {insert_, delete_range_, delete_event_, read_after_, count_steps_, count_all_, get_open_,
        set_open_, quarantine_, quarantine_event_, list_quarantine_, count_quarantine_}) {
    sqlite3_finalize(s);
  }
  sqlite3_close(db_);
}

absl::Status Spool::Exec(const char* sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &error) != SQLITE_OK) {
    absl::Status status = absl::UnavailableError(std::string("spool: ") + (error ? error : "?"));
    sqlite3_free(error);
    return status;
  }
  return absl::OkStatus();
}

absl::Status Spool::Prepare() {
  const std::pair<sqlite3_stmt**, const char*> statements[] = {
      {&insert_,
       "INSERT OR IGNORE INTO pending (kind, episode_id, step_index, payload) VALUES (?,?,?,?)"},
      {&delete_range_,
       "DELETE FROM pending WHERE kind=0 AND episode_id=? AND step_index BETWEEN ? AND ?"},
      {&delete_event_, "DELETE FROM pending WHERE kind=? AND episode_id=?"},
      {&read_after_,
       "SELECT sequence, kind, payload FROM pending WHERE sequence > ? ORDER BY sequence LIMIT ?"},
      {&count_steps_, "SELECT COUNT(*) FROM pending WHERE kind=0"},
      {&count_all_, "SELECT COUNT(*) FROM pending"},
      {&get_open_, "SELECT episode_id FROM open_episode WHERE slot=0"},
      {&set_open_, "INSERT OR REPLACE INTO open_episode (slot, episode_id) VALUES (0, ?)"},
      {&quarantine_,
       "INSERT OR REPLACE INTO quarantine (episode_id, step_index, reason, payload, "
       "quarantined_unix_ns) SELECT episode_id, step_index, ?, payload, ? FROM pending "
       "WHERE kind=0 AND episode_id=? AND step_index=?"},
      {&quarantine_event_,
       "INSERT OR REPLACE INTO quarantined_events (episode_id, kind, reason, payload, "
       "quarantined_unix_ns) SELECT episode_id, kind, ?, payload, ? FROM pending "
       "WHERE kind=? AND episode_id=?"},
      {&list_quarantine_,
       "SELECT episode_id, 0, step_index, reason, quarantined_unix_ns, payload FROM quarantine "
       "UNION ALL SELECT episode_id, kind, 0, reason, quarantined_unix_ns, payload "
       "FROM quarantined_events ORDER BY 5, 1, 2, 3"},
      {&count_quarantine_,
       "SELECT (SELECT COUNT(*) FROM quarantine) + (SELECT COUNT(*) FROM quarantined_events)"},
  };
  for (const auto& [statement, sql] : statements) {
    if (sqlite3_prepare_v2(db_, sql, -1, statement, nullptr) != SQLITE_OK) {
      return SqliteError(db_, std::string("preparing '") + sql + "'");
    }
  }
  return absl::OkStatus();
}

absl::Status Spool::InsertRow(int kind, const std::string& episode_id, int64_t step_index,
                              const std::string& payload) {
  StatementReset reset(insert_);
  sqlite3_bind_int(insert_, 1, kind);
  BindText(insert_, 2, episode_id);
  sqlite3_bind_int64(insert_, 3, step_index);
  sqlite3_bind_blob(insert_, 4, payload.data(), static_cast<int>(payload.size()), SQLITE_STATIC);
  if (sqlite3_step(insert_) != SQLITE_DONE) return SqliteError(db_, "appending");
  return absl::OkStatus();
}

absl::Status Spool::DeleteSteps(const std::string& episode_id, int64_t first_step,
                                int64_t last_step, const char* what) {
  StatementReset reset(delete_range_);
  BindText(delete_range_, 1, episode_id);
  sqlite3_bind_int64(delete_range_, 2, first_step);
  sqlite3_bind_int64(delete_range_, 3, last_step);
  if (sqlite3_step(delete_range_) != SQLITE_DONE) return SqliteError(db_, what);
  return absl::OkStatus();
}

absl::Status Spool::AppendSteps(const std::vector<drc::v1::StepRecord>& steps) {
  if (steps.empty()) return absl::OkStatus();
  DRC_RETURN_IF_ERROR(Exec("BEGIN IMMEDIATE"));
  std::string payload;
  for (const drc::v1::StepRecord& step : steps) {
    step.SerializeToString(&payload);
    if (absl::Status status = InsertRow(kKindStep, step.episode_id(), step.step_index(), payload);
        !status.ok()) {
      (void)Exec("ROLLBACK");
      return status;
    }
  }
  return Exec("COMMIT");
}

absl::Status Spool::AppendEpisodeEvent(const drc::v1::EpisodeEvent& event) {
  const int kind = event.has_end() ? kKindEpisodeEnd : kKindEpisodeStart;
  return InsertRow(kind, event.episode_id(), 0, event.SerializeAsString());
}

absl::Status Spool::Acknowledge(const drc::v1::StepAck& ack) {
  return Acknowledge(ack, SystemNowNs());
}

absl::Status Spool::Acknowledge(const drc::v1::StepAck& ack, int64_t now_unix_ns) {
  DRC_RETURN_IF_ERROR(Exec("BEGIN IMMEDIATE"));
  auto fail = [this](absl::Status status) {
    (void)Exec("ROLLBACK");
    return status;
  };
  for (const drc::v1::StepRange& range : ack.ranges()) {
    if (absl::Status deleted =
            DeleteSteps(range.episode_id(), range.first_step(), range.last_step(), "acknowledging");
        !deleted.ok()) {
      return fail(deleted);
    }
  }
  for (const drc::v1::EpisodeEventAck& event : ack.episode_events()) {
    for (const auto& [acked, kind] :
         {std::pair{event.start(), kKindEpisodeStart}, std::pair{event.end(), kKindEpisodeEnd}}) {
      if (!acked) continue;
      StatementReset reset(delete_event_);
      sqlite3_bind_int(delete_event_, 1, kind);
      BindText(delete_event_, 2, event.episode_id());
      if (sqlite3_step(delete_event_) != SQLITE_DONE) {
        return fail(SqliteError(db_, "acknowledging"));
      }
    }
  }
  // After the ranges: a step the server has stored is gone before a refusal could move it.
  for (const drc::v1::RejectedStep& rejected : ack.rejected()) {
    {
      StatementReset reset(quarantine_);
      BindText(quarantine_, 1, rejected.reason());
      sqlite3_bind_int64(quarantine_, 2, now_unix_ns);
      BindText(quarantine_, 3, rejected.episode_id());
      sqlite3_bind_int64(quarantine_, 4, rejected.step_index());
      if (sqlite3_step(quarantine_) != SQLITE_DONE) return fail(SqliteError(db_, "quarantining"));
      // Nothing was pending under that key (already moved, or acknowledged): nothing to delete.
      if (sqlite3_changes(db_) == 0) continue;
    }
    if (absl::Status deleted = DeleteSteps(rejected.episode_id(), rejected.step_index(),
                                           rejected.step_index(), "quarantining");
        !deleted.ok()) {
      return fail(deleted);
    }
  }
  for (const drc::v1::RejectedEpisodeEvent& rejected : ack.rejected_episode_events()) {
    const int kind = rejected.start() ? kKindEpisodeStart : kKindEpisodeEnd;
    {
      StatementReset reset(quarantine_event_);
      BindText(quarantine_event_, 1, rejected.reason());
      sqlite3_bind_int64(quarantine_event_, 2, now_unix_ns);
      sqlite3_bind_int(quarantine_event_, 3, kind);
      BindText(quarantine_event_, 4, rejected.episode_id());
      if (sqlite3_step(quarantine_event_) != SQLITE_DONE) {
        return fail(SqliteError(db_, "quarantining"));
      }
      if (sqlite3_changes(db_) == 0) continue;
    }
    StatementReset reset(delete_event_);
    sqlite3_bind_int(delete_event_, 1, kind);
    BindText(delete_event_, 2, rejected.episode_id());
    if (sqlite3_step(delete_event_) != SQLITE_DONE) return fail(SqliteError(db_, "quarantining"));
  }
  return Exec("COMMIT");
}

absl::StatusOr<std::vector<SpooledItem>> Spool::ReadAfter(int64_t after_sequence, int limit) {
  StatementReset reset(read_after_);
  sqlite3_bind_int64(read_after_, 1, after_sequence);
  sqlite3_bind_int(read_after_, 2, limit);
  std::vector<SpooledItem> items;
  int rc;
  while ((rc = sqlite3_step(read_after_)) == SQLITE_ROW) {
    SpooledItem item;
    item.sequence = sqlite3_column_int64(read_after_, 0);
    const int kind = sqlite3_column_int(read_after_, 1);
    const void* blob = sqlite3_column_blob(read_after_, 2);
    const int size = sqlite3_column_bytes(read_after_, 2);
    item.is_step = kind == kKindStep;
    const bool parsed =
        item.is_step ? item.step.ParseFromArray(blob, size) : item.event.ParseFromArray(blob, size);
    if (!parsed) {
      return absl::DataLossError("spool: item " + std::to_string(item.sequence) + " is corrupt");
    }
    items.push_back(std::move(item));
  }
  if (rc != SQLITE_DONE) return SqliteError(db_, "reading");
  return items;
}

absl::StatusOr<int64_t> Spool::Count(sqlite3_stmt* statement) {
  StatementReset reset(statement);
  if (sqlite3_step(statement) != SQLITE_ROW) return SqliteError(db_, "counting");
  return sqlite3_column_int64(statement, 0);
}

absl::StatusOr<std::string> Spool::OpenEpisode() {
  StatementReset reset(get_open_);
  const int rc = sqlite3_step(get_open_);
  if (rc == SQLITE_DONE) return std::string();
  if (rc != SQLITE_ROW) return SqliteError(db_, "reading the open episode");
  return std::string(reinterpret_cast<const char*>(sqlite3_column_text(get_open_, 0)));
}

absl::Status Spool::SetOpenEpisode(const std::string& episode_id) {
  StatementReset reset(set_open_);
  BindText(set_open_, 1, episode_id);
  if (sqlite3_step(set_open_) != SQLITE_DONE) return SqliteError(db_, "noting the open episode");
  return absl::OkStatus();
}

absl::StatusOr<int64_t> Spool::PendingSteps() { return Count(count_steps_); }
absl::StatusOr<int64_t> Spool::PendingItems() { return Count(count_all_); }
absl::StatusOr<int64_t> Spool::QuarantinedItems() { return Count(count_quarantine_); }

absl::StatusOr<std::vector<QuarantinedItem>> Spool::Quarantined() {
  StatementReset reset(list_quarantine_);
  std::vector<QuarantinedItem> items;
  auto text = [this](int column) {
    const unsigned char* value = sqlite3_column_text(list_quarantine_, column);
    return value ? std::string(reinterpret_cast<const char*>(value),
                               sqlite3_column_bytes(list_quarantine_, column))
                 : std::string();
  };
  int rc;
  while ((rc = sqlite3_step(list_quarantine_)) == SQLITE_ROW) {
    QuarantinedItem item;
    item.episode_id = text(0);
    const int kind = sqlite3_column_int(list_quarantine_, 1);
    item.kind = kind == kKindEpisodeStart ? QuarantinedItem::Kind::kEpisodeStart
                : kind == kKindEpisodeEnd ? QuarantinedItem::Kind::kEpisodeEnd
                                          : QuarantinedItem::Kind::kStep;
    item.step_index = static_cast<uint32_t>(sqlite3_column_int64(list_quarantine_, 2));
    item.reason = text(3);
    item.quarantined_unix_ns = sqlite3_column_int64(list_quarantine_, 4);
    if (const void* blob = sqlite3_column_blob(list_quarantine_, 5); blob != nullptr) {
      item.payload.assign(static_cast<const char*>(blob),
                          sqlite3_column_bytes(list_quarantine_, 5));
    }
    items.push_back(std::move(item));
  }
  if (rc != SQLITE_DONE) return SqliteError(db_, "listing the quarantine");
  return items;
}

}  // namespace drc::arm
