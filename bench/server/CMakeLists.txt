add_executable(server_bench server_bench.cc)
target_include_directories(server_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(server_bench PRIVATE drc_server drc_warnings)
