# Cross-component tests of drc-server: in-process servers and the real binary on 127.0.0.1.
drc_add_test(server_integration_test LABEL integration
  SOURCES server_test.cc
  LIBS drc_server drc_storage drc_proto drc_policy_artifact drc_client)
if(TARGET server_integration_test)
  target_compile_options(server_integration_test PRIVATE -Wno-missing-field-initializers)
endif()

drc_add_test(server_crash_test LABEL integration
  SOURCES crash_restart_test.cc
  LIBS drc_storage drc_proto drc_child_process gRPC::grpc++)
if(TARGET server_crash_test)
  target_compile_options(server_crash_test PRIVATE -Wno-missing-field-initializers)
  target_compile_definitions(server_crash_test PRIVATE DRC_SERVER_BINARY="$<TARGET_FILE:drc-server>")
  add_dependencies(server_crash_test drc-server)
endif()
