# libFuzzer targets: the server's decoders and validation layer, and the arm's safety limits
# under any input. Built only with -DDRC_BUILD_FUZZERS=ON in a clang build (deploy/fuzz.sh, which
# CI runs from deploy/test.sh); each runs for DRC_FUZZ_SECONDS as a CTest test labelled `fuzz`.
if(NOT DRC_BUILD_FUZZERS)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "DRC_BUILD_FUZZERS needs clang (libFuzzer): CXX=clang++, see deploy/fuzz.sh")
endif()
set(DRC_FUZZ_SECONDS 60 CACHE STRING "How long each fuzz test runs, in seconds")

add_library(drc_fuzz_support STATIC fuzz_support.cc)
target_include_directories(drc_fuzz_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_fuzz_support PRIVATE drc_warnings)

# `cmake --build <dir> --target drc_fuzzers` builds every fuzzer and only what they need.
add_custom_target(drc_fuzzers)

# drc_add_fuzzer(NAME SOURCES ... LIBS ...): one libFuzzer binary and its bounded CTest run.
function(drc_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} drc_fuzz_support drc_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(drc_fuzzers ${name})
  add_test(NAME ${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:${name}>
                   ${DRC_FUZZ_SECONDS})
  math(EXPR limit "${DRC_FUZZ_SECONDS} + 120")
  set_tests_properties(${name} PROPERTIES LABELS fuzz TIMEOUT ${limit})
endfunction()

drc_add_fuzzer(server_decoders_fuzzer SOURCES server_decoders_fuzzer.cc
               LIBS drc_server_convert drc_proto_convert)
drc_add_fuzzer(arm_safety_fuzzer SOURCES arm_safety_fuzzer.cc LIBS drc_core drc_proto_convert)
