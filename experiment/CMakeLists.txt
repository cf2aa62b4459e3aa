# drc-experiment: the paper's protocol through the real processes.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)

add_library(drc_experiment STATIC protocol.cc report.cc)
target_include_directories(drc_experiment PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_experiment
  PUBLIC drc_client drc_core drc_proto drc_proto_convert drc_child_process drc_stats
         nlohmann_json::nlohmann_json
         absl::status absl::statusor
  PRIVATE absl::synchronization drc_warnings)

add_executable(drc-experiment main.cc)
target_link_libraries(drc-experiment PRIVATE drc_experiment drc_lock_checks CLI11::CLI11
                      drc_warnings)

drc_add_test(experiment_report_test
  SOURCES report_test.cc
  LIBS drc_experiment)

drc_add_test(experiment_options_test
  SOURCES options_test.cc
  LIBS drc_experiment)
