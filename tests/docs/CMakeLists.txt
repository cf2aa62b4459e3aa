# The docs are true: every ```sh runnable block of README.md and docs/ runs as written (against a
# drc-server of its own on 127.0.0.1 where it needs one). Python 3, standard library only; the
# blocks themselves may use Debian's /usr/bin/python3 (docs/export.md's learner). It runs the
# binaries of the build tree (drc-server, drc-arm, drc-policy, drc-console, drc-experiment,
# drc-sim-replay, drc-policy-wrap), which every build makes.
add_test(NAME docs_runnable_blocks
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/runnable_blocks_test.py ${PROJECT_BINARY_DIR})
set_tests_properties(docs_runnable_blocks PROPERTIES TIMEOUT 300 LABELS integration)
