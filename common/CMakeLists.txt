# drc_log: the one logger per component (common/log.h).
find_package(spdlog CONFIG REQUIRED)
add_library(drc_log STATIC log.cc)
target_include_directories(drc_log PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_log PUBLIC spdlog::spdlog PRIVATE drc_warnings)

drc_add_test(log_test SOURCES log_test.cc LIBS drc_log)

# drc_file: whole-file reads (common/file.h).
add_library(drc_file STATIC file.cc)
target_include_directories(drc_file PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_file PUBLIC absl::statusor PRIVATE absl::strings drc_warnings)

# drc_child_process: start, watch and stop another program (common/child_process.h).
add_library(drc_child_process STATIC child_process.cc)
target_include_directories(drc_child_process PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_child_process PUBLIC absl::status absl::statusor
                                        PRIVATE absl::strings drc_warnings)

drc_add_test(child_process_test SOURCES child_process_test.cc LIBS drc_child_process)

# drc_stats: means, standard deviations, intervals and exact tests (common/stats.h), used by the
# store's statistics, the experiment's reports and drc-console.
add_library(drc_stats STATIC stats.cc)
target_include_directories(drc_stats PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_stats PRIVATE drc_warnings)

drc_add_test(stats_test SOURCES stats_test.cc LIBS drc_stats)

# drc_sha256: SHA-256 digests of policy artifacts (common/sha256.h), for the store, the
# artifact format, the server, the trainer, the arms and the client.
find_package(OpenSSL REQUIRED)
add_library(drc_sha256 STATIC sha256.cc)
target_include_directories(drc_sha256 PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_sha256 PRIVATE OpenSSL::Crypto drc_warnings)

drc_add_test(sha256_test SOURCES sha256_test.cc LIBS drc_sha256)

# drc_scheduling: real-time priority for the input path, normal for bulk threads
# (common/scheduling.h).
add_library(drc_scheduling STATIC scheduling.cc)
target_include_directories(drc_scheduling PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_scheduling PUBLIC absl::status PRIVATE absl::strings drc_warnings)

drc_add_test(scheduling_test SOURCES scheduling_test.cc LIBS drc_scheduling)

# drc_allocation_counter: heap blocks a thread allocates (common/allocation_counter.h); replaces
# the global operator new, so only tests and benchmarks link it.
add_library(drc_allocation_counter STATIC allocation_counter.cc)
target_include_directories(drc_allocation_counter PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_allocation_counter PRIVATE drc_warnings)

# drc_lock_checks: Abseil's lock-order checks off in the programs (common/lock_checks.h).
add_library(drc_lock_checks STATIC lock_checks.cc)
target_include_directories(drc_lock_checks PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_lock_checks PRIVATE absl::synchronization drc_warnings)

drc_add_test(lock_checks_test SOURCES lock_checks_test.cc LIBS drc_lock_checks
             absl::synchronization)
