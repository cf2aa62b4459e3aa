# The generated wire API of package drc.v1, one library for every component to link.
set(DRC_PROTO_FILES
  drc/v1/common.proto
  drc/v1/arm_link.proto
  drc/v1/operator.proto
  drc/v1/episodes.proto
  drc/v1/training.proto
  drc/v1/policies.proto
  drc/v1/trainer.proto
)

add_library(drc_proto STATIC ${DRC_PROTO_FILES})
target_link_libraries(drc_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
set(DRC_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${DRC_PROTO_OUT})
target_include_directories(drc_proto SYSTEM PUBLIC ${DRC_PROTO_OUT})
set_target_properties(drc_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

protobuf_generate(TARGET drc_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${DRC_PROTO_OUT})
protobuf_generate(TARGET drc_proto LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${DRC_PROTO_OUT})

drc_add_test(proto_test SOURCES proto_test.cc LIBS drc_proto)

# Conversions between core's value types and the wire messages (used by every gRPC adapter).
add_library(drc_proto_convert STATIC convert.cc)
target_include_directories(drc_proto_convert PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_proto_convert PUBLIC drc_proto drc_core PRIVATE drc_warnings)

drc_add_test(proto_convert_test SOURCES convert_test.cc LIBS drc_proto_convert)

# HOST:PORT checks shared by every binary's --listen / --server / --trainer flags.
add_library(drc_address STATIC address.cc)
target_include_directories(drc_address PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_address PUBLIC absl::status PRIVATE absl::strings drc_warnings)

drc_add_test(address_test SOURCES address_test.cc LIBS drc_address)

# drc_tls: gRPC TLS credentials from PEM files, one set of rules for every program.
add_library(drc_tls STATIC tls.cc)
target_include_directories(drc_tls PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_tls PUBLIC gRPC::grpc++ absl::statusor
                              PRIVATE drc_file absl::strings drc_warnings)
drc_add_test(tls_test SOURCES tls_test.cc LIBS drc_tls)
if(TARGET tls_test)
  target_compile_options(tls_test PRIVATE -Wno-missing-field-initializers)
endif()
