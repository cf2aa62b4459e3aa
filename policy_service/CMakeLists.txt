# drc_policy_api: the Policy interface alone (no torch), for code that only runs policies.
add_library(drc_policy_api INTERFACE)
target_include_directories(drc_policy_api INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_policy_api INTERFACE drc_core)
