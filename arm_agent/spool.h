#ifndef DRC_ARM_AGENT_SPOOL_H_
#define DRC_ARM_AGENT_SPOOL_H_

// The arm's local spool: every step record and episode event is written here (one SQLite
// transaction per append, synchronous=FULL) before it is sent, and deleted only when the server
// acknowledges it as durably stored. After a crash or a reconnect, whatever is still here is sent
// again; the server stores each (episode id, step index) once, so nothing is lost or doubled.
// A step or episode event the server rejects for good (StepAck.rejected,
// StepAck.rejected_episode_events) moves to the quarantine: kept with the server's reason for a
// person to look at, never sent again.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "drc/v1/arm_link.pb.h"

struct sqlite3;
struct sqlite3_stmt;

namespace drc::arm {

// One spooled message, in the order it was appended.
struct SpooledItem {
  int64_t sequence = 0;
  // Exactly one of these is set.
  bool is_step = false;
  drc::v1::StepRecord step;
  drc::v1::EpisodeEvent event;
};

// A step or episode event the server refused for good, as it was spooled.
struct QuarantinedItem {
  enum class Kind { kStep, kEpisodeStart, kEpisodeEnd };
  Kind kind = Kind::kStep;
  std::string episode_id;
  uint32_t step_index = 0;  // steps only
  // The server's reason, in words.
  std::string reason;
  // When the arm moved it here (system clock).
  int64_t quarantined_unix_ns = 0;
  // The serialized drc.v1.StepRecord (or EpisodeEvent), byte for byte what was sent.
  std::string payload;
};

// Thread-safety: not thread-safe; the arm agent serialises access with its own mutex.
class Spool {
 public:
  // Opens or creates the spool at `path` (":memory:" for tests). UNAVAILABLE / DATA_LOSS when
  // the file cannot be opened or is not a spool.
  static absl::StatusOr<std::unique_ptr<Spool>> Open(const std::string& path);
  ~Spool();
  Spool(const Spool&) = delete;
  Spool& operator=(const Spool&) = delete;

  // Appends in one durable transaction. A step already spooled (same episode and index) is
  // kept as it is (INVALID_ARGUMENT is not an error here: re-appending is idempotent).
  absl::Status AppendSteps(const std::vector<drc::v1::StepRecord>& steps);
  absl::Status AppendEpisodeEvent(const drc::v1::EpisodeEvent& event);

  // Deletes what the server acknowledged and, in the same transaction, moves the steps and
  // events it rejected from the pending items to the quarantine (stamped `now_unix_ns`; the
  // first overload reads the system clock). A rejected item that is no longer pending is ignored.
  absl::Status Acknowledge(const drc::v1::StepAck& ack);
  absl::Status Acknowledge(const drc::v1::StepAck& ack, int64_t now_unix_ns);

  // Up to `limit` items with sequence > after_sequence, oldest first.
  absl::StatusOr<std::vector<SpooledItem>> ReadAfter(int64_t after_sequence, int limit);

  // The episode the arm was recording, so an agent restarted after a crash can close it.
  // Empty when none.
  absl::StatusOr<std::string> OpenEpisode();
  absl::Status SetOpenEpisode(const std::string& episode_id);

  // Items still waiting for an acknowledgement.
  absl::StatusOr<int64_t> PendingSteps();
  absl::StatusOr<int64_t> PendingItems();

  // The quarantined steps and events, oldest first, and how many there are.
  absl::StatusOr<std::vector<QuarantinedItem>> Quarantined();
  absl::StatusOr<int64_t> QuarantinedItems();

 private:
  explicit Spool(sqlite3* db) : db_(db) {}
  absl::Status Exec(const char* sql);
  absl::Status Prepare();
  absl::Status InsertRow(int kind, const std::string& episode_id, int64_t step_index,
                         const std::string& payload);
  absl::StatusOr<int64_t> Count(sqlite3_stmt* statement);
  // Deletes the pending steps [first_step, last_step] of an episode; `what` names the work in
  // an error.
  absl::Status DeleteSteps(const std::string& episode_id, int64_t first_step, int64_t last_step,
                           const char* what);

  sqlite3* db_;
  sqlite3_stmt* insert_ = nullptr;
  sqlite3_stmt* delete_range_ = nullptr;
  sqlite3_stmt* delete_event_ = nullptr;
  sqlite3_stmt* read_after_ = nullptr;
  sqlite3_stmt* count_steps_ = nullptr;
  sqlite3_stmt* count_all_ = nullptr;
  sqlite3_stmt* get_open_ = nullptr;
  sqlite3_stmt* set_open_ = nullptr;
  sqlite3_stmt* quarantine_ = nullptr;
  sqlite3_stmt* quarantine_event_ = nullptr;
  sqlite3_stmt* list_quarantine_ = nullptr;
  sqlite3_stmt* count_quarantine_ = nullptr;
};

}  // namespace drc::arm

#endif  // DRC_ARM_AGENT_SPOOL_H_
