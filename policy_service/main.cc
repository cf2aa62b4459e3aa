// drc-policy: the training worker (Trainer service). See policy_service/trainer_service.h.

#include <csignal>
#include <cstdio>
#include <cstdlib>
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
  app.add_option("--token", options.service.token, "`trainer` role token for drc-server")
      ->required();
  app.add_option("--threads", options.service.threads, "torch threads per job")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  CLI11_PARSE(app, argc, argv);
  // Logs go to stderr; stdout carries only the "listening on" line for whoever started us, and
  // a reader that goes away must not kill the trainer.
  spdlog::set_default_logger(spdlog::stderr_color_mt("drc-policy"));
  std::signal(SIGPIPE, SIG_IGN);
  const absl::Status status = drc::policy::RunTrainerServer(options);
  if (!status.ok()) {
    std::fprintf(stderr, "drc-policy: %s\n", status.ToString().c_str());
    return 1;
  }
  return 0;
}
