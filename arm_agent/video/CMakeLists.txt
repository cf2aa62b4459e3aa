# drc_video: episode video recording (MJPG .avi) with targets and corrections drawn in.
find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio)
find_package(fmt CONFIG REQUIRED)
add_library(drc_video STATIC
  episode_recorder.cc
)
target_include_directories(drc_video PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_video PUBLIC drc_core ${OpenCV_LIBS} absl::status absl::statusor
                      PRIVATE fmt::fmt drc_warnings)

drc_add_test(video_episode_recorder_test SOURCES episode_recorder_test.cc LIBS drc_video drc_sim)
