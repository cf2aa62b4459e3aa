# drc-policy as a process: a fake drc-server (Episodes + Policies) in the test, the real binary.
if(DRC_BUILD_TESTS)
  drc_add_test(policy_trainer_binary_test LABEL integration
    SOURCES trainer_binary_test.cc
    LIBS drc_policy drc_policy_synthetic drc_proto drc_proto_convert drc_child_process)
  target_compile_definitions(policy_trainer_binary_test PRIVATE
    DRC_POLICY_BINARY="$<TARGET_FILE:drc-policy>")
  add_dependencies(policy_trainer_binary_test drc-policy)
endif()
