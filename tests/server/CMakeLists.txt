# Cross-component tests of drc-server: in-process servers and the real binary on 127.0.0.1.
drc_add_unit_test(server_integration_test
  SOURCES server_test.cc
  LIBS drc_server drc_storage drc_proto)
if(TARGET server_integration_test)
  target_compile_options(server_integration_test PRIVATE -Wno-missing-field-initializers)
endif()
