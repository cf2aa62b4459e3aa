# The main job end to end: drc-experiment --quick against the real binaries. Registered with a
# plain add_test (not test discovery) so it can have its own, longer timeout.
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
add_executable(experiment_quick_test experiment_quick_test.cc)
target_link_libraries(experiment_quick_test PRIVATE drc_experiment SQLite::SQLite3
  nlohmann_json::nlohmann_json drc_warnings GTest::gtest GTest::gtest_main)
target_compile_definitions(experiment_quick_test PRIVATE
  DRC_EXPERIMENT_BINARY="$<TARGET_FILE:drc-experiment>" DRC_BUILD_DIR="${PROJECT_BINARY_DIR}")
# The binaries it starts must be built first (a missing one makes the test fail, saying which).
foreach(binary drc-experiment drc-server drc-arm drc-policy drc-console drc-sim-replay)
  if(TARGET ${binary})
    add_dependencies(experiment_quick_test ${binary})
  endif()
endforeach()
add_test(NAME experiment_quick COMMAND experiment_quick_test)
set_tests_properties(experiment_quick PROPERTIES TIMEOUT 900 LABELS e2e)

# The real server killed under real arms: nothing lost, nothing doubled.
add_executable(server_crash_real_arms_test server_crash_real_arms_test.cc)
target_link_libraries(server_crash_real_arms_test PRIVATE drc_experiment SQLite::SQLite3
  drc_warnings GTest::gtest GTest::gtest_main)
target_compile_definitions(server_crash_real_arms_test PRIVATE
  DRC_SERVER_BINARY="$<TARGET_FILE:drc-server>" DRC_ARM_BINARY="$<TARGET_FILE:drc-arm>")
add_dependencies(server_crash_real_arms_test drc-server drc-arm)
add_test(NAME server_crash_real_arms COMMAND server_crash_real_arms_test)
set_tests_properties(server_crash_real_arms PROPERTIES TIMEOUT 180 LABELS e2e)

# A refused arm says why: unknown, missing or wrong-role token, another arm's named token, an id
# in use; the arm and the console refuse an address without a port.
add_executable(arm_login_test arm_login_test.cc)
target_link_libraries(arm_login_test PRIVATE drc_child_process drc_file drc_warnings GTest::gtest
  GTest::gtest_main)
target_compile_definitions(arm_login_test PRIVATE
  DRC_SERVER_BINARY="$<TARGET_FILE:drc-server>" DRC_ARM_BINARY="$<TARGET_FILE:drc-arm>"
  DRC_CONSOLE_BINARY="$<TARGET_FILE:drc-console>")
add_dependencies(arm_login_test drc-server drc-arm drc-console)
add_test(NAME arm_login COMMAND arm_login_test)
set_tests_properties(arm_login PROPERTIES TIMEOUT 120 LABELS integration)

# The learning loop: demos, a first policy, corrections, automatic retraining, rollout.
add_executable(learning_loop_test learning_loop_test.cc)
target_link_libraries(learning_loop_test PRIVATE drc_client drc_child_process drc_warnings GTest::gtest
  GTest::gtest_main)
target_compile_definitions(learning_loop_test PRIVATE
  DRC_SERVER_BINARY="$<TARGET_FILE:drc-server>" DRC_ARM_BINARY="$<TARGET_FILE:drc-arm>"
  DRC_POLICY_BINARY="$<TARGET_FILE:drc-policy>" DRC_CONSOLE_BINARY="$<TARGET_FILE:drc-console>"
  DRC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(learning_loop_test drc-server drc-arm drc-policy drc-console)
# Plaintext, then mutual TLS (deploy/make-certs.sh's certificates; needs openssl).
add_test(NAME learning_loop COMMAND learning_loop_test)
set_tests_properties(learning_loop PROPERTIES TIMEOUT 600 LABELS e2e)

# The systemd units and example configs of deploy/ run as written (temporary paths and ports).
add_executable(deploy_units_test deploy_units_test.cc)
target_link_libraries(deploy_units_test PRIVATE drc_child_process drc_file drc_scheduling
  nlohmann_json::nlohmann_json
  drc_warnings GTest::gtest GTest::gtest_main)
target_compile_definitions(deploy_units_test PRIVATE
  DRC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DRC_BUILD_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(deploy_units_test drc-server drc-arm drc-policy drc-console)
add_test(NAME deploy_units COMMAND deploy_units_test)
set_tests_properties(deploy_units PROPERTIES TIMEOUT 120 LABELS integration)
