# drc_core: the correction laws and control-step logic. Eigen and abseil only; no I/O.
add_library(drc_core STATIC
  adaptive_decay.cc
  arm_controller.cc
  chunk_executor.cc
  correction.cc
  mode_machine.cc
  operator_input.cc
  pose.cc
  safety_limiter.cc
  stall_timer.cc
)
target_include_directories(drc_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_core PUBLIC Eigen3::Eigen absl::status absl::statusor PRIVATE drc_warnings)

drc_add_test(core_test
  SOURCES
    adaptive_decay_test.cc
    arm_controller_test.cc
    chunk_executor_test.cc
    correction_test.cc
    mode_machine_test.cc
    operator_input_test.cc
    pose_test.cc
    safety_limiter_test.cc
    stall_timer_test.cc
  LIBS drc_core)
