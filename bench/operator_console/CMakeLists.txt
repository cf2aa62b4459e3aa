# What drc-console adds to the input path: device event -> OperatorInput -> on the wire.
add_executable(console_bench console_bench.cc)
target_include_directories(console_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(console_bench PRIVATE drc_console benchmark::benchmark drc_warnings)
