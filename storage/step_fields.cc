#include "storage/step_fields.h"

#include <initializer_list>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace drc::storage {
namespace {

// The columns one field of the given kind takes (storage/step_fields.def explains the kinds).
// A composite kind names its columns `<prefix><suffix>`; the others use the name as it is.
struct KindLayout {
  const char* sql_type;
  std::initializer_list<const char*> suffixes;
};

constexpr KindLayout kText{"TEXT", {""}};
constexpr KindLayout kInt{"INTEGER", {""}};
constexpr KindLayout kReal{"REAL", {""}};
constexpr KindLayout kBool{"INTEGER", {""}};
constexpr KindLayout kEnum{"INTEGER", {""}};
constexpr KindLayout kFloats{"BLOB", {""}};
constexpr KindLayout kPose{"REAL", {"_x", "_y", "_z", "_qw", "_qx", "_qy", "_qz"}};
constexpr KindLayout kAction{"REAL", {"_x", "_y", "_z", "_qw", "_qx", "_qy", "_qz", "_open"}};
constexpr KindLayout kOffset{"REAL", {"_dx", "_dy", "_dz", "_rx", "_ry", "_rz"}};
constexpr KindLayout kSafetyFlags{"INTEGER", {""}};
constexpr KindLayout kSegment{"INTEGER", {""}};

std::vector<StepColumn> BuildColumns() {
  std::vector<StepColumn> columns;
  auto add = [&columns](const KindLayout& layout, const char* column, const char* member,
                        const char* unit) {
    for (const char* suffix : layout.suffixes) {
      columns.push_back({absl::StrCat(column, suffix), layout.sql_type, member, unit});
    }
  };
#define DRC_STEP_FIELD(member, column, kind, unit, wire_get, wire_set) \
  add(k##kind, #column, #member, unit);
#include "storage/step_fields.def"
  return columns;
}

}  // namespace

const std::vector<StepColumn>& StepColumns() {
  static const std::vector<StepColumn>* const kColumns =
      new std::vector<StepColumn>(BuildColumns());
  return *kColumns;
}

const std::string& StepColumnList() {
  static const std::string* const kList = new std::string(absl::StrJoin(
      StepColumns(), ", ", [](std::string* out, const StepColumn& c) { out->append(c.name); }));
  return *kList;
}

}  // namespace drc::storage
