add_executable(server_bench server_bench.cc)
target_include_directories(server_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(server_bench PRIVATE drc_server drc_lock_checks drc_warnings)

# drc-server as a fleet deploys it: the real binary, N arm processes, a console process, and a
# gRPC ping-pong between two processes as the floor.
find_package(CLI11 CONFIG REQUIRED)
add_executable(fleet_bench fleet_bench.cc)
target_include_directories(fleet_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fleet_bench PRIVATE drc_proto drc_child_process drc_scheduling drc_lock_checks
                      CLI11::CLI11 drc_warnings)
target_compile_definitions(fleet_bench PRIVATE DRC_SERVER_BINARY="$<TARGET_FILE:drc-server>")
add_dependencies(fleet_bench drc-server)

# hub_bench: an input's cost inside the Hub and what it waits behind (view ticks, telemetry).
add_executable(hub_bench hub_bench.cc)
target_include_directories(hub_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hub_bench PRIVATE drc_server drc_allocation_counter drc_lock_checks drc_log
                      drc_warnings benchmark::benchmark)

# lock_check_bench: what Abseil's lock-order checks cost each absl::Mutex (common/lock_checks.h).
add_executable(lock_check_bench lock_check_bench.cc)
target_include_directories(lock_check_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(lock_check_bench PRIVATE drc_lock_checks absl::synchronization CLI11::CLI11
                      drc_warnings)
