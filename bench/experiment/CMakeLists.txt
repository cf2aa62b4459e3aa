# Cross-process benchmarks of the lockstep clock: real drc-server, drc-arm and drc-console.
add_executable(lockstep_bench lockstep_bench.cc)
target_link_libraries(lockstep_bench PRIVATE drc_experiment drc_client drc_warnings)
target_compile_definitions(lockstep_bench PRIVATE DRC_BUILD_DIR="${PROJECT_BINARY_DIR}")
foreach(binary drc-server drc-arm drc-console)
  if(TARGET ${binary})
    add_dependencies(lockstep_bench ${binary})
  endif()
endforeach()
