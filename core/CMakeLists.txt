# drc_core: the correction laws and control-step logic. Eigen and abseil only; no I/O.
add_library(drc_core STATIC
  pose.cc
)
target_include_directories(drc_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_core PUBLIC Eigen3::Eigen absl::status absl::statusor PRIVATE drc_warnings)
