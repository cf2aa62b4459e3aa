#include "server/server.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <signal.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "common/file.h"
#include "common/log.h"
#include "common/scheduling.h"
#include "core/status_macros.h"
#include "grpcpp/grpcpp.h"
#include "proto/address.h"
#include "proto/limits.h"
#include "proto/tls.h"
#include "server/arm_link_service.h"
#include "server/auth.h"
#include "server/heap_trim.h"
#include "server/hub.h"
#include "server/metrics.h"
#include "server/operator_service.h"
#include "server/query_services.h"
#include "server/reader_pool.h"
#include "server/training.h"
#include "storage/writer.h"

namespace drc::server {
namespace {

std::shared_ptr<spdlog::logger> Log() { return common::ComponentLogger("server"); }

int64_t WallClockNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentials(const ServerOptions& o) {
  return tls::ServerCredentials(
      {.cert = o.tls_cert, .key = o.tls_key, .client_ca = o.tls_client_ca});
}

}  // namespace

struct Server::Impl {
  ServerOptions options;
  std::function<int64_t()> clock = WallClockNs;
  // Shared with the TLS port's TokenMetadataProcessor, which gRPC may hold past Shutdown.
  std::shared_ptr<const TokenTable> tokens;
  std::unique_ptr<Metrics> metrics;
  std::unique_ptr<storage::Writer> writer;
  std::unique_ptr<ReaderPool> readers;
  std::unique_ptr<Hub> hub;
  std::unique_ptr<TrainingManager> training;
  std::unique_ptr<ArmLinkService> arm_link;
  std::unique_ptr<OperatorService> operator_service;
  std::unique_ptr<EpisodesService> episodes;
  std::unique_ptr<PoliciesService> policies;
  std::unique_ptr<TrainingService> training_service;
  std::unique_ptr<grpc::Server> grpc_server;
  int port = 0;
  bool shut_down = false;

  absl::Mutex housekeeping_mu;
  bool housekeeping_stop ABSL_GUARDED_BY(housekeeping_mu) = false;
  std::thread housekeeping;

  // Every second the writer's queue and the process's memory, every five the database size,
  // for the metrics; every heap_trim_period_s freed heap pages back to the system. Bulk work:
  // under --realtime-priority it runs one priority below the input path (common/scheduling.h),
  // real-time still, so no ordinary thread preempts a trim while it holds malloc's locks
  // (gRPC's threads can; with the trim off the 64-arm p99.9 was no lower,
  // bench/server/runs/rt_below_trim.txt).
  void Housekeeping() {
    common::UseRealtimePriorityBelowInput();
    for (int tick = 0;; ++tick) {
      {
        absl::MutexLock lock(&housekeeping_mu);
        if (housekeeping_stop) return;
      }
      metrics->SetWriterQueued(writer->queued_weight());
      if (options.heap_trim_period_s > 0 && tick % options.heap_trim_period_s == 0) {
        // Holds each arena's lock while it releases its pages: a thread allocating meanwhile
        // waits (drc_heap_trim_seconds; fleet_bench prints them).
        metrics->ObserveHeapTrim(TrimHeap());
      }
      metrics->SampleMemory(storage::Store::ProcessMemoryBytes());
      if (tick % 5 == 0) {
        readers->Post([m = metrics.get()](storage::Store& store) {
          absl::StatusOr<int64_t> size = store.SizeBytes();
          if (size.ok()) m->SetDbSize(*size);
        });
      }
      absl::MutexLock lock(&housekeeping_mu);
      housekeeping_mu.AwaitWithTimeout(absl::Condition(&housekeeping_stop), absl::Seconds(1));
    }
  }
};

absl::StatusOr<std::unique_ptr<Server>> Server::Start(const ServerOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  if (options.db_path.empty()) return absl::InvalidArgumentError("--db is required");
  if (const std::filesystem::path directory = std::filesystem::path(options.db_path).parent_path();
      options.db_path != ":memory:" && !directory.empty() &&
      !std::filesystem::is_directory(directory)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--db ", options.db_path, ": the directory ", directory.string(),
                     " does not exist (create it, or give another path)"));
  }
  if (options.tokens_file.empty()) {
    return absl::InvalidArgumentError("--tokens is required (authentication is always on)");
  }
  if (options.retrain_every < 0) return absl::InvalidArgumentError("--retrain-every must be >= 0");
  if (options.heap_trim_period_s < 0) {
    return absl::InvalidArgumentError("--heap-trim-period-s must be >= 0 (0 = never)");
  }
  if (options.tls_bind_names && options.tls_client_ca.empty()) {
    return absl::InvalidArgumentError(
        "--tls-bind-names needs mutual TLS (--tls-client-ca): without client certificates "
        "there is no name to bind a token to");
  }
  if (absl::Status s = address::CheckHostPort(options.listen, address::Use::kListen); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("--listen: ", s.message()));
  }
  if (!options.trainer_address.empty()) {
    if (absl::Status s = address::CheckHostPort(options.trainer_address, address::Use::kDial);
        !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("--trainer: ", s.message()));
    }
  }
  DRC_ASSIGN_OR_RETURN(TokenTable tokens, TokenTable::Load(options.tokens_file));
  impl->tokens = std::make_shared<const TokenTable>(std::move(tokens));
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials = ServerCredentials(options);
  if (!credentials.ok()) return credentials.status();
  if (!options.tls_cert.empty()) {
    // Refuse calls without a known token before their requests are read (server/auth.h).
    (*credentials)
        ->SetAuthMetadataProcessor(
            std::make_shared<TokenMetadataProcessor>(impl->tokens, options.tls_bind_names));
  }

  impl->metrics = std::make_unique<Metrics>();
  if (!options.metrics_address.empty()) {
    absl::Status s = impl->metrics->StartExposer(options.metrics_address);
    if (!s.ok()) return s;
  }

  storage::StoreOptions store_options;
  store_options.path = options.db_path;
  store_options.images = options.images;
  store_options.image_dir = options.image_dir;
  DRC_ASSIGN_OR_RETURN(std::unique_ptr<storage::Writer> writer,
                       storage::Writer::Open(store_options));
  impl->writer = std::move(writer);
  DRC_ASSIGN_OR_RETURN(std::unique_ptr<ReaderPool> readers,
                       ReaderPool::Open(store_options, std::max(1, options.reader_threads)));
  impl->readers = std::move(readers);

  HubOptions hub_options;
  hub_options.ping_period_ns = options.ping_period_ms * 1'000'000;
  hub_options.dead_after_ns = options.dead_after_ms * 1'000'000;
  hub_options.view_period_ns = options.view_period_ms * 1'000'000;
  impl->hub =
      std::make_unique<Hub>(hub_options, impl->writer.get(), impl->metrics.get(), impl->clock);
  {
    DRC_ASSIGN_OR_RETURN(std::unique_ptr<storage::Store> store,
                         storage::Store::Open(store_options));
    absl::Status s = impl->hub->Load(*store);
    if (!s.ok()) return s;
  }

  TrainingOptions training_options;
  training_options.trainer_address = options.trainer_address;
  training_options.trainer_token = options.trainer_token;
  training_options.retrain_every = options.retrain_every;
  DRC_RETURN_IF_ERROR(options.retraining.Validate());
  training_options.retraining = options.retraining;
  if (!options.trainer_ca.empty()) {
    // The server's own certificate is its client identity to a trainer that asks for one
    // (drc-policy --tls-ca: mutual TLS).
    DRC_ASSIGN_OR_RETURN(
        std::shared_ptr<grpc::ChannelCredentials> credentials,
        tls::ClientCredentials(
            {.ca = options.trainer_ca, .cert = options.tls_cert, .key = options.tls_key}));
    training_options.trainer_credentials = std::move(credentials);
  }
  {
    DRC_ASSIGN_OR_RETURN(std::unique_ptr<storage::Store> store,
                         storage::Store::Open(store_options));
    impl->training =
        std::make_unique<TrainingManager>(training_options, impl->writer.get(), std::move(store),
                                          impl->hub.get(), impl->metrics.get(), impl->clock);
  }
  absl::Status started = impl->training->Start();
  if (!started.ok()) return started;

  ServiceDeps deps;
  deps.tokens = impl->tokens.get();
  deps.hub = impl->hub.get();
  deps.writer = impl->writer.get();
  deps.readers = impl->readers.get();
  deps.metrics = impl->metrics.get();
  deps.training = impl->training.get();
  deps.clock = impl->clock;
  impl->arm_link = std::make_unique<ArmLinkService>(deps);
  impl->operator_service = std::make_unique<OperatorService>(deps);
  impl->episodes = std::make_unique<EpisodesService>(deps);
  impl->policies = std::make_unique<PoliciesService>(deps);
  impl->training_service = std::make_unique<TrainingService>(deps);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  // A port another process holds is refused, not shared (gRPC's default SO_REUSEPORT would
  // split the arms' connections between two servers without a word).
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.AddListeningPort(options.listen, *credentials, &impl->port);
  // One limit for every method (gRPC C++ has no other): the largest legitimate message, an arm's
  // step with four full frames. An unauthenticated plaintext unary call is parsed up to this
  // size before its handler refuses it; ImportPolicy streams, so no method needs more.
  builder.SetMaxReceiveMessageSize(static_cast<int>(limits::kMaxServerReceiveBytes));
  // No drc client compresses, and a compressed body is inflated before any handler can check its
  // token: a 254 kB gzip request of zeros made the server allocate 270 MB (issue 14). With the
  // algorithms disabled, gRPC refuses such a call from its grpc-encoding header, before the body.
  builder.SetCompressionAlgorithmSupportStatus(GRPC_COMPRESS_DEFLATE, false);
  builder.SetCompressionAlgorithmSupportStatus(GRPC_COMPRESS_GZIP, false);
  builder.RegisterService(impl->arm_link.get());
  builder.RegisterService(impl->operator_service.get());
  builder.RegisterService(impl->episodes.get());
  builder.RegisterService(impl->policies.get());
  builder.RegisterService(impl->training_service.get());
  impl->grpc_server = builder.BuildAndStart();
  if (!impl->grpc_server || impl->port == 0) {
    impl->training->Stop();
    return absl::UnavailableError(
        absl::StrCat("cannot listen on ", options.listen, ": is another process using the port?"));
  }
  impl->hub->Start();
  // Sampled once here so the gauges hold a value from the first scrape on.
  impl->metrics->SampleMemory(storage::Store::ProcessMemoryBytes());
  impl->housekeeping = std::thread([i = impl.get()] { i->Housekeeping(); });
  Log()->info("listening on {} (port {}), database {}, {} tokens, TLS {}, trainer {}",
              options.listen, impl->port, options.db_path, impl->tokens->size(),
              options.tls_cert.empty() ? "off" : (options.tls_client_ca.empty() ? "on" : "mutual"),
              options.trainer_address.empty() ? "none" : options.trainer_address);
  return std::unique_ptr<Server>(new Server(std::move(impl)));
}

Server::Server(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Server::~Server() { Shutdown(); }

int Server::port() const { return impl_->port; }
int Server::metrics_port() const { return impl_->metrics->port(); }

void Server::Shutdown() {
  Impl& i = *impl_;
  if (i.shut_down) return;
  i.shut_down = true;
  Log()->info("shutting down: closing streams, committing, closing the database");
  {
    absl::MutexLock lock(&i.housekeeping_mu);
    i.housekeeping_stop = true;
  }
  if (i.housekeeping.joinable()) i.housekeeping.join();
  i.hub->Stop();
  i.training->Stop();
  i.hub->CloseAll(grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down"));
  i.grpc_server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  i.readers->Shutdown();
  i.writer->Flush();
  i.writer->Stop();
  // The step counts are the ones /metrics shows (drc_steps_ingested_total), so that the line
  // and the metrics cannot disagree about what "rejected" means.
  const Metrics::StepTotals steps = i.metrics->step_totals();
  Log()->info(
      "stopped: {} transactions, {} steps stored, {} duplicates, {} rejected ({} invalid, {} "
      "refused by the store), {} not stored for now (their arms send them again)",
      i.writer->counters().transactions, steps.stored, steps.duplicate, steps.rejected(),
      steps.invalid, steps.refused_by_store, steps.failed);
}

Metrics::StepTotals Server::step_totals() const { return impl_->metrics->step_totals(); }

int RunServer(const ServerOptions& options) {
  // Block the stop signals in every thread (gRPC's and ours inherit the mask) and take them
  // synchronously below, so shutdown runs on this thread and not in a signal handler.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  absl::StatusOr<std::unique_ptr<Server>> server = Server::Start(options);
  if (!server.ok()) {
    std::fprintf(stderr, "drc-server: %s\n", server.status().ToString().c_str());
    return 1;
  }
  std::string host = options.listen.substr(0, options.listen.rfind(':'));
  std::printf("drc-server listening on %s:%d\n", host.c_str(), (*server)->port());
  std::fflush(stdout);
  int signal_number = 0;
  sigwait(&signals, &signal_number);
  Log()->info("received signal {}", signal_number);
  (*server)->Shutdown();
  return 0;
}

}  // namespace drc::server
