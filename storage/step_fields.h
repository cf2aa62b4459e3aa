#ifndef DRC_STORAGE_STEP_FIELDS_H_
#define DRC_STORAGE_STEP_FIELDS_H_

// The columns of the `steps` table as storage/step_fields.def defines them: what the store
// inserts and selects, what the schema test compares with the migrated database, and what
// docs/storage.md lists. The order is the .def's, which is the order of INSERT and SELECT.

#include <string>
#include <vector>

namespace drc::storage {

struct StepColumn {
  std::string name;      // "gp_x"
  std::string sql_type;  // "REAL", "INTEGER", "TEXT" or "BLOB"
  std::string member;    // the storage::StepRow member it holds: "gripper_pose"
  std::string unit;      // the .def's unit text
};

// Every column, once, in insert order. Built on first use; thread-safe.
const std::vector<StepColumn>& StepColumns();

// "episode_id, step_index, ...": the column names joined for INSERT and SELECT.
const std::string& StepColumnList();

}  // namespace drc::storage

#endif  // DRC_STORAGE_STEP_FIELDS_H_
