# drc_server: the hub's library (registry, routing, services); drc-server: its thin main.
find_package(spdlog CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)

# drc_server_convert: the validation layer and the wire <-> row conversions, pure functions
# (linked by the libFuzzer targets of tests/fuzz without the rest of the server).
add_library(drc_server_convert STATIC convert.cc)
target_include_directories(drc_server_convert PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_server_convert
  PUBLIC drc_proto absl::status PRIVATE absl::strings drc_warnings)

add_library(drc_server STATIC
  arm_link_service.cc
  attention.cc
  auth.cc
  auto_retraining.cc
  heap_trim.cc
  hub.cc
  metrics.cc
  operator_service.cc
  outgoing_queue.cc
  query_services.cc
  reader_pool.cc
  server.cc
  training.cc
)
target_include_directories(drc_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_server
  PUBLIC drc_proto drc_proto_convert drc_server_convert drc_storage drc_core gRPC::grpc++ absl::status absl::statusor
         absl::synchronization
  PRIVATE drc_policy_artifact drc_file drc_scheduling drc_tls gRPC::grpc++_reflection drc_log prometheus-cpp::pull absl::strings
          absl::str_format drc_address drc_warnings)

add_executable(drc-server main.cc)
set_target_properties(drc-server PROPERTIES OUTPUT_NAME drc-server)
target_link_libraries(drc-server PRIVATE drc_server drc_scheduling drc_lock_checks CLI11::CLI11
                      spdlog::spdlog drc_warnings)

drc_add_test(server_test
  SOURCES attention_test.cc auth_test.cc convert_test.cc heap_trim_test.cc
  LIBS drc_server)

# Its own binary: it counts allocations, which replaces the global operator new.
drc_add_test(outgoing_queue_test SOURCES outgoing_queue_test.cc
  LIBS drc_server drc_allocation_counter)
