# drc_policy_api: the Policy interface alone (no torch), for code that only runs policies.
add_library(drc_policy_api INTERFACE)
target_include_directories(drc_policy_api INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(drc_policy_api INTERFACE drc_core)

find_package(Torch REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

# drc_policy_artifact: artifact format, datasets, sampler and noise schedule. No torch, so the
# server and tools can verify artifacts cheaply.
add_library(drc_policy_artifact STATIC
  artifact.cc
  batch_sampler.cc
  dataset.cc
  noise_schedule.cc
)
target_link_libraries(drc_policy_artifact
  PUBLIC drc_policy_api drc_core drc_sha256 absl::status absl::statusor
  PRIVATE nlohmann_json::nlohmann_json absl::strings drc_warnings)

# drc_policy: the learned policies (LoadPolicy) and the trainer. The only torch code lives in
# models.cc and trainer.cc.
add_library(drc_policy STATIC
  models.cc
  torchscript_import.cc
  trainer.cc
)
target_link_libraries(drc_policy
  PUBLIC drc_policy_artifact
  PRIVATE torch drc_log absl::strings nlohmann_json::nlohmann_json drc_warnings)

# Synthetic demonstrations for tests and benchmarks of the learner.
add_library(drc_policy_synthetic STATIC synthetic_demos.cc)
target_link_libraries(drc_policy_synthetic PUBLIC drc_policy_artifact PRIVATE drc_warnings)

# The Trainer gRPC service and its client of the server's Episodes/Policies.
add_library(drc_policy_trainer_service STATIC trainer_service.cc)
target_link_libraries(drc_policy_trainer_service
  PUBLIC drc_policy drc_proto drc_client
  PRIVATE drc_proto_convert drc_address drc_log absl::strings absl::synchronization drc_warnings)

# drc-policy-wrap: a TorchScript module as a checked artifact (drc-console policies import).
add_executable(drc-policy-wrap wrap_main.cc)
target_link_libraries(drc-policy-wrap PRIVATE drc_policy drc_file CLI11::CLI11 absl::strings
                                              drc_warnings)

add_executable(drc-policy main.cc)
target_link_libraries(drc-policy PRIVATE drc_policy_trainer_service drc_tls drc_lock_checks
                      CLI11::CLI11 spdlog::spdlog drc_warnings)

drc_add_test(policy_artifact_test
  SOURCES artifact_test.cc batch_sampler_test.cc noise_schedule_test.cc dataset_test.cc
  LIBS drc_policy_artifact drc_policy_synthetic)
drc_add_test(policy_models_test
  SOURCES models_test.cc torchscript_test.cc
  LIBS drc_policy torch nlohmann_json::nlohmann_json)
drc_add_test(policy_trainer_test
  SOURCES trainer_test.cc
  LIBS drc_policy drc_policy_synthetic)
