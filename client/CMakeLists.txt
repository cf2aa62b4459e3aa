# drc_client: the one client of drc-server's API (client/server_client.h), for drc-console,
# drc-experiment and the tests.
add_library(drc_client STATIC server_client.cc)
target_include_directories(drc_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_client
  PUBLIC drc_proto gRPC::grpc++ absl::status absl::statusor
  PRIVATE drc_address drc_tls drc_sha256 absl::strings drc_warnings)

drc_add_test(client_test SOURCES server_client_test.cc LIBS drc_client drc_sha256)
