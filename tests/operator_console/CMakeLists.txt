# drc-console against the real drc-server and drc-arm (simulated), all on 127.0.0.1. The test
# talks to them only through their command lines (drc-console --json), as a script would.
find_package(nlohmann_json CONFIG REQUIRED)
# The export/import test runs Debian's python3 with python3-h5py, python3-numpy and
# python3-torch (deploy/install-deps.sh), not whichever python3 is first on PATH.
set(DRC_PYTHON "/usr/bin/python3" CACHE FILEPATH "python3 with h5py, numpy and torch")
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBEVDEV REQUIRED IMPORTED_TARGET libevdev)

if(TARGET drc-server AND TARGET drc-arm AND TARGET drc-console)
  add_executable(console_e2e_test console_e2e_test.cc)
  target_include_directories(console_e2e_test PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(console_e2e_test PRIVATE nlohmann_json::nlohmann_json PkgConfig::LIBEVDEV
    drc_child_process drc_scheduling drc_warnings GTest::gtest GTest::gtest_main)
  target_compile_definitions(console_e2e_test PRIVATE
    DRC_SERVER_BINARY="$<TARGET_FILE:drc-server>"
    DRC_ARM_BINARY="$<TARGET_FILE:drc-arm>"
    DRC_CONSOLE_BINARY="$<TARGET_FILE:drc-console>"
    DRC_PYTHON="${DRC_PYTHON}"
    DRC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(console_e2e_test drc-server drc-arm drc-console)
  gtest_discover_tests(console_e2e_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS integration)
endif()
