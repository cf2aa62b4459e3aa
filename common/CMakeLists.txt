# drc_log: the one logger per component (common/log.h).
find_package(spdlog CONFIG REQUIRED)
add_library(drc_log STATIC log.cc)
target_include_directories(drc_log PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_log PUBLIC spdlog::spdlog PRIVATE drc_warnings)

drc_add_test(log_test SOURCES log_test.cc LIBS drc_log)
