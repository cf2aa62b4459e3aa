# Benchmarks of the arm agent. Sim: step, render and perception time; scripted-policy scores.
add_executable(sim_bench sim_bench.cc)
target_link_libraries(sim_bench PRIVATE drc_sim drc_perception benchmark::benchmark drc_warnings)

add_executable(sim_scripted_eval sim_scripted_eval.cc)
target_link_libraries(sim_scripted_eval PRIVATE drc_sim drc_warnings)
