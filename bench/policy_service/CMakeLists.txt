# policy_bench: inference latency, training time and peak memory of the learned policies.
find_package(CLI11 CONFIG REQUIRED)
add_executable(policy_bench policy_bench.cc)
target_link_libraries(policy_bench PRIVATE drc_policy drc_policy_synthetic CLI11::CLI11
                                           drc_warnings)
