# drc_console: the operator's program as a library (gRPC client, query commands and their
# formatting, input sources, the simulated expert, the live operate session); drc-console: its
# thin main.
find_package(spdlog CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBEVDEV REQUIRED IMPORTED_TARGET libevdev)
set(CURSES_NEED_NCURSES TRUE)
find_package(Curses REQUIRED)
# JPEG frames are decoded for the export; the camera window (--view) is optional, built only
# when OpenCV's highgui is installed.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs highgui)
# The robomimic export (episodes export) writes HDF5 with the C library (Debian's
# libhdf5-dev; its pkg-config file, since CMake's FindHDF5 needs the C language enabled).
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)

add_library(drc_console STATIC
  commands.cc
  episode_runner.cc
  evdev_input.cc
  export.cc
  format.cc
  input_encoder.cc
  input_record.cc
  keyboard_input.cc
  live_view.cc
  names.cc
  operate.cc
  robomimic_writer.cc
  sim_expert.cc
)
target_include_directories(drc_console PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(drc_console SYSTEM PRIVATE ${CURSES_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(drc_console
  PUBLIC drc_client drc_proto drc_proto_convert drc_core gRPC::grpc++ absl::status absl::statusor
         nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::LIBEVDEV ${CURSES_LIBRARIES} PkgConfig::HDF5 drc_log absl::strings
          absl::str_format absl::synchronization absl::time drc_address drc_child_process drc_file drc_stats drc_tls
          drc_policy_artifact
          drc_warnings
          opencv_core opencv_imgproc opencv_imgcodecs)
if(OpenCV_FOUND AND OpenCV_highgui_FOUND OR TARGET opencv_highgui)
  target_sources(drc_console PRIVATE camera_view.cc)
  target_compile_definitions(drc_console PRIVATE DRC_CONSOLE_HAVE_HIGHGUI=1)
  target_link_libraries(drc_console PRIVATE opencv_highgui)
endif()

add_executable(drc-console main.cc)
target_link_libraries(drc-console PRIVATE drc_console drc_scheduling drc_lock_checks CLI11::CLI11
                      drc_warnings)
# policies import runs drc-policy-wrap (the TorchScript check needs libtorch; the console not).
if(TARGET drc-policy-wrap)
  add_dependencies(drc-console drc-policy-wrap)
endif()

drc_add_test(console_test
  SOURCES
    client_test.cc
    episode_runner_test.cc
    evdev_input_test.cc
    format_test.cc
    input_encoder_test.cc
    input_record_test.cc
    keyboard_input_test.cc
    live_view_test.cc
    sim_expert_test.cc
  LIBS drc_console PkgConfig::LIBEVDEV)
