# Cross-component tests of drc-arm's agent: the real control loop, sim backend, perception and
# spool against a fake in-process ArmLink server on 127.0.0.1.
drc_add_test(arm_agent_link_test LABEL integration
  SOURCES agent_link_test.cc fake_arm_link_server.cc
  LIBS drc_arm_agent drc_sim drc_perception drc_proto drc_proto_convert drc_policy_artifact)
