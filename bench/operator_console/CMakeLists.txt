# What drc-console adds to the input path: device event -> OperatorInput -> on the wire.
add_executable(console_bench console_bench.cc)
target_include_directories(console_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(console_bench PRIVATE drc_console benchmark::benchmark drc_warnings)

# drc-console episodes export against a real drc-server: steps/s and the console's peak RSS.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(export_bench export_bench.cc)
target_include_directories(export_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_include_directories(export_bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(export_bench PRIVATE drc_storage drc_child_process CLI11::CLI11
                      nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs
                      drc_warnings)
target_compile_definitions(export_bench PRIVATE
  DRC_SERVER_BINARY="$<TARGET_FILE:drc-server>"
  DRC_CONSOLE_BINARY="$<TARGET_FILE:drc-console>")
add_dependencies(export_bench drc-server drc-console)
