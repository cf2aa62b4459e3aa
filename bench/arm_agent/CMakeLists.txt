# Benchmarks of the arm agent. Sim: step, render and perception time; scripted-policy scores.
add_executable(sim_bench sim_bench.cc)
target_link_libraries(sim_bench PRIVATE drc_sim drc_perception benchmark::benchmark drc_warnings)

add_executable(sim_scripted_eval sim_scripted_eval.cc)
target_link_libraries(sim_scripted_eval PRIVATE drc_sim drc_warnings)

# Control-loop period jitter at 100 Hz with a null backend and with the sim (prints its figures).
find_package(CLI11 CONFIG REQUIRED)
add_executable(loop_jitter loop_jitter.cc)
target_link_libraries(loop_jitter PRIVATE drc_arm_agent drc_sim drc_perception CLI11::CLI11
                      drc_warnings)
