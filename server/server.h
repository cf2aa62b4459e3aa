#ifndef DRC_SERVER_SERVER_H_
#define DRC_SERVER_SERVER_H_

// drc-server assembled: the store writer and readers, the hub, the training manager, the gRPC
// services (ArmLink, Operator, Episodes, Training, Policies, health, reflection) and the metrics
// endpoint.
//
// Thread-safety: Start and Shutdown are called from one thread; port() from any.

#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "server/auto_retraining.h"
#include "server/metrics.h"
#include "storage/store.h"

namespace drc::server {

struct ServerOptions {
  // host:port to listen on; port 0 picks a free one (see Server::port()).
  std::string listen = "127.0.0.1:7700";
  std::string db_path;
  std::string tokens_file;
  // PEM files; TLS when cert and key are set, mutual TLS when client_ca is set as well.
  std::string tls_cert;
  std::string tls_key;
  std::string tls_client_ca;
  // Under mutual TLS: a named token only with a client certificate of the same name (server/auth.h,
  // TokenMetadataProcessor). Refused at start without tls_client_ca.
  bool tls_bind_names = false;
  int retrain_every = 10;
  // What the automatic jobs train (the experiment's main protocol by default).
  AutoRetraining retraining;
  std::string trainer_address;
  std::string trainer_token;
  // PEM root certificate for a TLS trainer; empty = plaintext to the trainer.
  std::string trainer_ca;
  // host:port for the Prometheus endpoint; empty = none.
  std::string metrics_address;
  storage::ImageStorage images = storage::ImageStorage::kBlob;
  std::string image_dir;
  int reader_threads = 2;
  // Keepalive and view periods (defaults: 250 ms ping, 1 s dead, 50 ms view).
  int64_t ping_period_ms = 250;
  int64_t dead_after_ms = 1000;
  int64_t view_period_ms = 50;
  // Every this many seconds the pages of freed heap memory go back to the system, so the
  // resident size stays flat after bursts of traffic (server/heap_trim.h); 0 = never.
  int heap_trim_period_s = 1;
};

class Server {
 public:
  // Opens the database, loads state and starts serving. Errors name what failed (a bad tokens
  // file, a certificate that cannot be read, a port in use, ...).
  static absl::StatusOr<std::unique_ptr<Server>> Start(const ServerOptions& options);
  // Shuts down if still running.
  ~Server();

  // The port actually bound.
  int port() const;
  // The port of the Prometheus endpoint; 0 without --metrics.
  int metrics_port() const;
  // What became of the steps arms sent since the start (the counts of /metrics and of the
  // shutdown line). Any thread.
  Metrics::StepTotals step_totals() const;
  // Stops accepting calls, closes every stream, cancels training, commits what is queued and
  // closes the database. Idempotent.
  void Shutdown();

  struct Impl;

 private:
  explicit Server(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Runs a server until SIGTERM or SIGINT, then shuts it down cleanly. Returns the exit code.
int RunServer(const ServerOptions& options);

}  // namespace drc::server

#endif  // DRC_SERVER_SERVER_H_
