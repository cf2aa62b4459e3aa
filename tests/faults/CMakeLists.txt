# The fault suite: kill -9 of drc-server, drc-arm, drc-policy and drc-console at seeded random
# points, and link faults (delay, a 5 s blackhole, resets) through a TCP proxy of its own, all on
# 127.0.0.1; after each trial, SQL checks that every recorded step is stored exactly once
# (docs/faults.md). Python 3, standard library only.
set(DRC_FAULTS_BINARIES drc-server drc-arm drc-policy drc-console)
set(DRC_FAULTS_HAVE_BINARIES TRUE)
foreach(binary ${DRC_FAULTS_BINARIES})
  if(NOT TARGET ${binary})
    set(DRC_FAULTS_HAVE_BINARIES FALSE)
  endif()
endforeach()
if(DRC_FAULTS_HAVE_BINARIES)
  add_test(NAME fault_suite
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/fault_suite.py ${PROJECT_BINARY_DIR})
  set_tests_properties(fault_suite PROPERTIES TIMEOUT 600 LABELS integration)
endif()
