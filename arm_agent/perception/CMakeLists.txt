# drc_perception: colour-agnostic image features and the policy observation (OpenCV).
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_library(drc_perception STATIC
  features.cc
)
target_include_directories(drc_perception PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_perception PUBLIC drc_core ${OpenCV_LIBS} absl::status absl::statusor
                      PRIVATE drc_warnings)
target_include_directories(drc_perception SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

drc_add_test(perception_features_test SOURCES features_test.cc LIBS drc_perception drc_sim)
