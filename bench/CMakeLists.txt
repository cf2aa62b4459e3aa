# Benchmarks, one folder per component.
foreach(component core storage server arm_agent policy_service operator_console experiment)
  if(${component} IN_LIST DRC_COMPONENTS)
    add_subdirectory(${component})
  endif()
endforeach()
