# Benchmarks, one folder per component; a folder joins once it has a CMakeLists.txt.
foreach(component core storage server arm_agent policy_service operator_console experiment)
  if(${component} IN_LIST DRC_COMPONENTS AND
     EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
