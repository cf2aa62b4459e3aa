# policy_bench: inference latency, training time and peak memory of the learned policies.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(Torch REQUIRED)
add_executable(policy_bench policy_bench.cc)
target_link_libraries(policy_bench PRIVATE drc_policy drc_policy_synthetic torch CLI11::CLI11
                                           nlohmann_json::nlohmann_json drc_warnings)

# policy_sensitivity: how much a stored policy's targets follow its observed pose (why a DRC
# offset is taken once or re-added every chunk).
add_library(drc_stored_policy STATIC stored_policy.cc)
target_include_directories(drc_stored_policy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_stored_policy PUBLIC drc_policy drc_storage PRIVATE drc_warnings)
add_executable(policy_sensitivity policy_sensitivity.cc)
target_link_libraries(policy_sensitivity PRIVATE drc_stored_policy CLI11::CLI11 drc_warnings)

# policy_replay: a stored policy's prediction beside the executed action at every step of stored
# episodes (whether a policy reproduces its own training labels).
add_executable(policy_replay policy_replay.cc)
target_link_libraries(policy_replay PRIVATE drc_stored_policy CLI11::CLI11 drc_warnings)
