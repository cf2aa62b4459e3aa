# drc-arm: the agent on a robot's computer, and the parts it is built from.
find_package(SQLite3 REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

add_subdirectory(perception)
add_subdirectory(sim)
add_subdirectory(video)

# The spool, the server link and the policy reassembly: the arm's I/O, no backend.
add_library(drc_arm_link STATIC
  policy_assembler.cc
  server_link.cc
  spool.cc
)
target_include_directories(drc_arm_link PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_arm_link
  PUBLIC drc_proto drc_core absl::synchronization
  PRIVATE drc_policy_artifact drc_tls SQLite::SQLite3 drc_log drc_warnings)

# The agent: control loop, inference and recorder threads around any ArmBackend.
add_library(drc_arm_agent STATIC
  agent.cc
  arm_clock.cc
  inference_worker.cc
  loop_inbox.cc
  policy_updater.cc
  recorder.cc
)
target_include_directories(drc_arm_agent PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(drc_arm_agent SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(drc_arm_agent
  PUBLIC drc_arm_link drc_policy_api drc_proto_convert absl::synchronization ${OpenCV_LIBS}
  PRIVATE drc_log drc_scheduling drc_warnings)

add_library(drc_arm_app STATIC arm_app.cc)
target_link_libraries(drc_arm_app
  PUBLIC drc_arm_agent
  PRIVATE drc_sim drc_perception drc_video drc_policy drc_address drc_file drc_tls spdlog::spdlog
          drc_warnings)

add_executable(drc-arm main.cc)
target_link_libraries(drc-arm PRIVATE drc_arm_app drc_scheduling drc_lock_checks CLI11::CLI11
                      drc_warnings)

drc_add_test(arm_link_test
  SOURCES spool_test.cc policy_assembler_test.cc spsc_ring_test.cc
  LIBS drc_arm_link drc_policy_artifact)

drc_add_test(arm_clock_test SOURCES arm_clock_test.cc LIBS drc_arm_agent)

# The agent's thread parts on their own (the whole agent: tests/arm_agent).
drc_add_test(arm_agent_parts_test
  SOURCES inference_worker_test.cc policy_updater_test.cc loop_inbox_test.cc recorder_test.cc
  LIBS drc_arm_agent drc_policy_artifact)
