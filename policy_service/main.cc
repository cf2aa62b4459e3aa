// drc-policy: the training worker (Trainer service). See policy_service/trainer_service.h.

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "CLI/CLI.hpp"
#include "policy_service/trainer_service.h"
#include "spdlog/sinks/stdout_color_sinks.h"
#include "spdlog/spdlog.h"

int main(int argc, char** argv) {
  drc::policy::ExecWithThreadEnvironment(argv);
  drc::policy::TrainerServerOptions options;
  CLI::App app{"drc-policy: trains policies for drc-server (the Trainer service)"};
  app.add_option("--listen", options.listen_address, "host:port to serve on (port 0 = any)")
      ->capture_default_str();
  app.add_option("--server", options.service.server_address, "drc-server host:port")->required();
  auto* token =
      app.add_option("--token", options.service.token, "`trainer` role token for drc-server");
  std::string token_file;
  app.add_option("--token-file", token_file, "file holding the token (instead of --token)")
      ->excludes(token)
      ->check(CLI::ExistingFile);
  app.add_option("--threads", options.service.threads, "torch threads per job")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (!token_file.empty()) {
    std::ifstream in(token_file);
    std::getline(in, options.service.token);
  }
  if (options.service.token.empty()) {
    std::fprintf(stderr, "drc-policy: give the trainer token with --token or --token-file\n");
    return 2;
  }
  // Logs go to stderr; stdout carries only the "listening on" line for whoever started us, and
  // a reader that goes away must not kill the trainer.
  spdlog::set_default_logger(spdlog::stderr_color_mt("drc-policy"));
  spdlog::set_level(spdlog::level::from_str(log_level));
  std::signal(SIGPIPE, SIG_IGN);
  const absl::Status status = drc::policy::RunTrainerServer(options);
  if (!status.ok()) {
    std::fprintf(stderr, "drc-policy: %s\n", status.ToString().c_str());
    return 1;
  }
  return 0;
}
