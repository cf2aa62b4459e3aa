cmake_minimum_required(VERSION 3.25)
project(drc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(DRC_BUILD_TESTS "Build unit and cross-component tests" ON)
option(DRC_BUILD_BENCHMARKS "Build the benchmarks in bench/" ON)
# The libFuzzer targets of tests/fuzz, in a clang build of their own (deploy/fuzz.sh).
option(DRC_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
# How much debug information -g gives: "full" (a debugger sees locals) or "lines" (-g1: function
# names and line tables, enough for backtraces and sanitizer reports). CI builds with "lines":
# each file compiles 25-35 % faster here (tests/server/server_test.cc 29 s against 20 s).
set(DRC_DEBUG_INFO "full" CACHE STRING "Debug information: full or lines")
set_property(CACHE DRC_DEBUG_INFO PROPERTY STRINGS full lines)
if(DRC_DEBUG_INFO STREQUAL "lines")
  add_compile_options($<$<CONFIG:RelWithDebInfo,Debug>:-g1>)
elseif(NOT DRC_DEBUG_INFO STREQUAL "full")
  message(FATAL_ERROR "DRC_DEBUG_INFO is '${DRC_DEBUG_INFO}'; it must be full or lines")
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(absl CONFIG REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(Threads REQUIRED)

# Warnings apply to our own targets only, never to generated code (see proto/CMakeLists.txt).
add_library(drc_warnings INTERFACE)
target_compile_options(drc_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)

if(DRC_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  include(GoogleTest)
endif()
if(DRC_BUILD_FUZZERS)
  enable_testing()
endif()
if(DRC_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG REQUIRED)
endif()

# drc_add_test(NAME [LABEL unit|integration] SOURCES ... LIBS ...): one gtest binary whose tests
# are registered with CTest under LABEL. `unit` (the default): in-process, deterministic, seconds
# (`ctest -L unit`); `integration`: starts real servers or binaries on 127.0.0.1. The end-to-end
# tests of tests/end_to_end are labelled `e2e` there.
function(drc_add_test name)
  if(NOT DRC_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} drc_warnings GTest::gtest GTest::gtest_main
                                        GTest::gmock)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 LABELS ${ARG_LABEL})
endfunction()

# Components in dependency order.
# DRC_COMPONENTS narrows the build to some of them (e.g. "proto;core") for quick work on a part.
set(DRC_ALL_COMPONENTS proto client core storage policy_service arm_agent server operator_console
    experiment tests)
set(DRC_COMPONENTS "${DRC_ALL_COMPONENTS}" CACHE STRING "Component folders to build")
# common/ (the logger every component uses) always builds.
add_subdirectory(common)
foreach(component ${DRC_ALL_COMPONENTS})
  if(${component} IN_LIST DRC_COMPONENTS)
    add_subdirectory(${component})
  endif()
endforeach()
if(DRC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
