// The step record table (storage/step_fields.def) against the migrated schema and the store's
// insert and select: every line has its columns, and every field comes back as it went in.
// server/convert_test.cc checks the same table against the wire message.

#include "storage/step_fields.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "core/intervention.h"
#include "storage/store.h"

namespace drc::storage {
namespace {

// Sets a value that no other field of the row has: `next` counts up, so the columns of one
// composite field hold increasing numbers in member order.
void Distinct(std::string* v, int* next) { *v = "text-" + std::to_string((*next)++); }
void Distinct(double* v, int* next) { *v = 0.5 + (*next)++; }
void Distinct(bool* v, int* /*next*/) { *v = true; }
void Distinct(std::vector<float>* v, int* next) {
  *v = {static_cast<float>(*next), static_cast<float>(*next) + 0.25f};
  ++*next;
}
template <typename T>
void Distinct(T* v, int* next) {  // the integers and enum numbers
  *v = static_cast<T>((*next)++);
}
void Distinct(PoseValue* p, int* next) {
  for (double* v : {&p->x_m, &p->y_m, &p->z_m, &p->qw, &p->qx, &p->qy, &p->qz}) Distinct(v, next);
}
void Distinct(ActionValue* a, int* next) {
  Distinct(&a->pose, next);
  Distinct(&a->gripper_opening, next);
}
void Distinct(OffsetValue* o, int* next) {
  for (double* v : {&o->dx_m, &o->dy_m, &o->dz_m, &o->rx_rad, &o->ry_rad, &o->rz_rad}) {
    Distinct(v, next);
  }
}

// Field-by-field equality, so a failure names the member.
bool Same(const PoseValue& a, const PoseValue& b) {
  return a.x_m == b.x_m && a.y_m == b.y_m && a.z_m == b.z_m && a.qw == b.qw && a.qx == b.qx &&
         a.qy == b.qy && a.qz == b.qz;
}
bool Same(const ActionValue& a, const ActionValue& b) {
  return Same(a.pose, b.pose) && a.gripper_opening == b.gripper_opening;
}
bool Same(const OffsetValue& a, const OffsetValue& b) {
  return a.dx_m == b.dx_m && a.dy_m == b.dy_m && a.dz_m == b.dz_m && a.rx_rad == b.rx_rad &&
         a.ry_rad == b.ry_rad && a.rz_rad == b.rz_rad;
}
template <typename T>
bool Same(const T& a, const T& b) {
  return a == b;
}

StepRow EveryFieldDistinct() {
  StepRow row;
  int next = 1;
#define DRC_STEP_FIELD(member, column, kind, unit, wire_get, wire_set) Distinct(&row.member, &next);
#include "storage/step_fields.def"
  row.mode = 2;    // a real segment comes out of ClassifyStep for these
  row.method = 1;  // (the numbers themselves are not checked by the store)
  return row;
}

class StepFieldsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = std::filesystem::temp_directory_path() /
            ("drc_step_fields_test_" + std::to_string(::getpid()) + ".db");
    std::filesystem::remove(path_);
  }
  void TearDown() override {
    for (const char* suffix : {"", "-wal", "-shm"}) {
      std::filesystem::remove(path_.string() + suffix);
    }
  }

  // Rows of a read-only query on the file, each column as text ("NULL" for null).
  std::vector<std::vector<std::string>> Query(const std::string& sql) {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open_v2(path_.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    sqlite3_stmt* stmt = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK)
        << sql << ": " << sqlite3_errmsg(db);
    std::vector<std::vector<std::string>> rows;
    while (stmt != nullptr && sqlite3_step(stmt) == SQLITE_ROW) {
      std::vector<std::string>& row = rows.emplace_back();
      for (int i = 0; i < sqlite3_column_count(stmt); ++i) {
        const unsigned char* text = sqlite3_column_text(stmt, i);
        row.push_back(text == nullptr ? "NULL" : reinterpret_cast<const char*>(text));
      }
    }
    sqlite3_finalize(stmt);
    sqlite3_close(db);
    return rows;
  }

  std::filesystem::path path_;
};

TEST_F(StepFieldsTest, TheMigratedSchemaHasExactlyTheTablesColumns) {
  { ASSERT_TRUE(Store::Open({.path = path_.string()}).ok()); }
  std::vector<std::pair<std::string, std::string>> in_schema;
  for (const auto& row : Query("SELECT name, type FROM pragma_table_info('steps')")) {
    in_schema.emplace_back(row[0], row[1]);
  }
  std::vector<std::pair<std::string, std::string>> in_table;
  for (const StepColumn& c : StepColumns()) in_table.emplace_back(c.name, c.sql_type);
  std::sort(in_schema.begin(), in_schema.end());
  std::sort(in_table.begin(), in_table.end());
  EXPECT_EQ(in_schema, in_table)
      << "storage/step_fields.def and the migrations in storage/schema.cc disagree";
}

TEST_F(StepFieldsTest, EveryFieldIsStoredInItsOwnColumnsAndReadBack) {
  const StepRow sent = EveryFieldDistinct();
  {
    auto store = Store::Open({.path = path_.string()});
    ASSERT_TRUE(store.ok()) << store.status();
    ASSERT_EQ((*store)->InsertSteps({sent}).inserted, 1u);
    auto back = (*store)->ReadSteps(sent.episode_id, -1, 10, false);
    ASSERT_TRUE(back.ok()) << back.status();
    ASSERT_EQ(back->size(), 1u);
    StepRow expected = sent;
    expected.segment =
        static_cast<int>(core::ClassifyStep(sent.pedal_held, sent.method == 1, sent.decay_factor));
    const StepRow& got = back->front();
#define DRC_STEP_FIELD(member, column, kind, unit, wire_get, wire_set) \
  EXPECT_TRUE(Same(got.member, expected.member)) << "StepRow::" #member " did not come back";
#include "storage/step_fields.def"
  }
  // Each column holds a value of its declared type.
  for (const StepColumn& c : StepColumns()) {
    auto rows = Query("SELECT typeof(" + c.name + ") FROM steps");
    ASSERT_EQ(rows.size(), 1u) << c.name;
    std::string type = rows[0][0];
    std::transform(type.begin(), type.end(), type.begin(), ::toupper);
    EXPECT_EQ(type, c.sql_type) << c.name;
  }
  // And by name, one field of each composite kind column by column (the kinds share their
  // layout): a column named for one member never holds another.
  const std::vector<std::string> pose =
      Query(
          "SELECT gp_x, gp_y, gp_z, gp_qw, gp_qx, gp_qy, gp_qz, pa_open, "
          "off_dx, off_dy, off_dz, off_rx, off_ry, off_rz FROM steps")
          .at(0);
  const PoseValue& gp = sent.gripper_pose;
  const OffsetValue& off = sent.offset;
  const std::vector<double> want = {
      gp.x_m,     gp.y_m,    gp.z_m,   gp.qw,
      gp.qx,      gp.qy,     gp.qz,    sent.policy_action.gripper_opening,
      off.dx_m,   off.dy_m,  off.dz_m, off.rx_rad,
      off.ry_rad, off.rz_rad};
  ASSERT_EQ(pose.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) EXPECT_EQ(std::stod(pose[i]), want[i]) << "column " << i;
}

// docs/storage.md lists every column for people reading the file with sqlite3.
TEST(StepFieldsDocsTest, TheStorageDocNamesEveryColumn) {
  std::ifstream in(std::string(DRC_SOURCE_DIR) + "/docs/storage.md");
  ASSERT_TRUE(in) << "docs/storage.md not found under " << DRC_SOURCE_DIR;
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const StepColumn& c : StepColumns()) {
    EXPECT_NE(doc.find("`" + c.name + "`"), std::string::npos)
        << "docs/storage.md does not list the steps column " << c.name;
  }
}

}  // namespace
}  // namespace drc::storage
