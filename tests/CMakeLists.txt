# Cross-component tests that start real binaries on 127.0.0.1; one folder per area.
foreach(area server arm_agent policy_service operator_console end_to_end docs faults fuzz)
  add_subdirectory(${area})
endforeach()
