add_executable(core_bench control_step_bench.cc)
target_link_libraries(core_bench PRIVATE drc_core drc_warnings benchmark::benchmark)
