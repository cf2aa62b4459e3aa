# policy_bench: inference latency, training time and peak memory of the learned policies.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(Torch REQUIRED)
add_executable(policy_bench policy_bench.cc)
target_link_libraries(policy_bench PRIVATE drc_policy drc_policy_synthetic torch CLI11::CLI11
                                           nlohmann_json::nlohmann_json drc_warnings)

# policy_sensitivity: how much a stored policy's targets follow its observed pose (why a DRC
# offset is taken once or re-added every chunk).
add_executable(policy_sensitivity policy_sensitivity.cc)
target_link_libraries(policy_sensitivity PRIVATE drc_policy drc_storage CLI11::CLI11 drc_warnings)
