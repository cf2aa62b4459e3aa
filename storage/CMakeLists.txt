# drc_storage: the SQLite episode store (schema, migrations, group-commit writer, queries).
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)

add_library(drc_storage STATIC
  schema.cc
  step_fields.cc
  store.cc
  writer.cc
)
target_include_directories(drc_storage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_storage
  PUBLIC absl::status absl::statusor absl::synchronization Threads::Threads drc_sha256
  PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json absl::strings drc_stats
          drc_warnings)

drc_add_test(storage_test SOURCES step_fields_test.cc store_test.cc writer_test.cc LIBS drc_storage SQLite::SQLite3)
if(TARGET storage_test)
  # Designated initializers that leave members at their defaults are the point in these tests.
  target_compile_options(storage_test PRIVATE -Wno-missing-field-initializers)
  # StepFieldsDocsTest reads docs/storage.md.
  target_compile_definitions(storage_test PRIVATE DRC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
