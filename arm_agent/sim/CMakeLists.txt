# drc_sim: the simulated arm backend, its renderer and the sim-only scripted policy.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_library(drc_sim STATIC
  arm_model.cc
  camera_model.cc
  open_loop_runner.cc
  renderer.cc
  scripted_policy.cc
  sim_backend.cc
  sim_params.cc
  sim_world.cc
)
target_include_directories(drc_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_sim PUBLIC drc_core drc_perception drc_policy_api ${OpenCV_LIBS}
                      absl::status absl::statusor PRIVATE drc_warnings)

drc_add_test(sim_arm_model_test SOURCES arm_model_test.cc LIBS drc_sim)
drc_add_test(sim_world_test SOURCES sim_world_test.cc LIBS drc_sim)
drc_add_test(sim_renderer_test SOURCES renderer_test.cc LIBS drc_sim)
drc_add_test(sim_backend_test SOURCES sim_backend_test.cc LIBS drc_sim)
drc_add_test(sim_scripted_policy_test SOURCES scripted_policy_test.cc LIBS drc_sim)

# drc-sim-replay: stored simulated episodes replayed for their ground truth (a diagnostic).
find_package(CLI11 CONFIG REQUIRED)
add_executable(drc-sim-replay sim_replay_main.cc)
target_link_libraries(drc-sim-replay PRIVATE drc_sim drc_storage CLI11::CLI11 drc_warnings)
