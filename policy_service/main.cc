// drc-policy: the training worker (Trainer service). See policy_service/trainer_service.h.

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "CLI/CLI.hpp"
#include "common/lock_checks.h"
#include "policy_service/trainer_service.h"
#include "proto/tls.h"
#include "spdlog/sinks/stdout_color_sinks.h"
#include "spdlog/spdlog.h"

int main(int argc, char** argv) {
  drc::policy::ExecWithThreadEnvironment(argv);
  drc::common::TurnOffLockOrderChecks();  // before any thread starts (common/lock_checks.h)
  drc::policy::TrainerServerOptions options;
  CLI::App app{"drc-policy: trains policies for drc-server (the Trainer service)"};
  app.add_option("--listen", options.listen_address, "host:port to serve on (port 0 = any)")
      ->capture_default_str();
  drc::client::ConnectionOptions& server = options.service.server;
  app.add_option("--server", server.server, "drc-server host:port")->required();
  auto* token = app.add_option("--token", server.token, "`trainer` role token for drc-server");
  std::string token_file;
  app.add_option("--token-file", token_file, "file holding the token (instead of --token)")
      ->excludes(token)
      ->check(CLI::ExistingFile);
  auto* accept = app.add_option("--accept-token", options.service.accept_token,
                                "token drc-server presents when it calls Train (its "
                                "--trainer-token); without it any caller may start a job");
  std::string accept_file;
  app.add_option("--accept-token-file", accept_file, "file holding --accept-token")
      ->excludes(accept)
      ->check(CLI::ExistingFile);
  drc::tls::ClientFiles tls_files;
  app.add_option("--tls-ca", tls_files.ca,
                 "CA of drc-server's certificate (TLS to the server); with --tls-cert, also the "
                 "CA the server's client certificate must chain to on the Trainer port");
  app.add_option("--tls-cert", tls_files.cert,
                 "this trainer's certificate: serves the Trainer port with TLS and is its client "
                 "certificate to drc-server (mutual TLS)");
  app.add_option("--tls-key", tls_files.key, "the private key of --tls-cert");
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
    std::getline(in, server.token);
  }
  if (!accept_file.empty()) {
    std::ifstream in(accept_file);
    std::getline(in, options.service.accept_token);
  }
  if (server.token.empty()) {
    std::fprintf(stderr, "drc-policy: give the trainer token with --token or --token-file\n");
    return 2;
  }
  // Logs go to stderr; stdout carries only the "listening on" line for whoever started us, and
  // a reader that goes away must not kill the trainer.
  spdlog::set_default_logger(spdlog::stderr_color_mt("drc-policy"));
  spdlog::set_level(spdlog::level::from_str(log_level));
  server.tls_ca_file = tls_files.ca;
  server.tls_cert_file = tls_files.cert;
  server.tls_key_file = tls_files.key;
  // The client side's files are checked here too, so that a bad one is refused at once.
  absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> to_server =
      drc::tls::ClientCredentials(tls_files);
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> listening =
      tls_files.cert.empty() && tls_files.key.empty()
          ? drc::tls::ServerCredentials({})
          : drc::tls::ServerCredentials(
                {.cert = tls_files.cert, .key = tls_files.key, .client_ca = tls_files.ca});
  for (const absl::Status& status : {to_server.status(), listening.status()}) {
    if (!status.ok()) {
      std::fprintf(stderr, "drc-policy: %s\n", std::string(status.message()).c_str());
      return 2;
    }
  }
  options.listen_credentials = *listening;
  if (options.service.accept_token.empty()) {
    spdlog::warn("no --accept-token: any caller that reaches the Trainer port can start a job");
  }
  std::signal(SIGPIPE, SIG_IGN);
  const absl::Status status = drc::policy::RunTrainerServer(options);
  if (!status.ok()) {
    std::fprintf(stderr, "drc-policy: %s\n", status.ToString().c_str());
    return 1;
  }
  return 0;
}
