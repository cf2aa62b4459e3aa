#ifndef DRC_STORAGE_SCHEMA_H_
#define DRC_STORAGE_SCHEMA_H_

// The schema as a list of migrations. Migration i (0-based) takes a database from schema
// version i to i + 1; the version lives in the one-row table schema_version. Never edit a
// migration that has shipped: append a new one and raise kSchemaVersion in store.h.

#include <string>
#include <vector>

namespace drc::storage {

const std::vector<std::string>& Migrations();

}  // namespace drc::storage

#endif  // DRC_STORAGE_SCHEMA_H_
