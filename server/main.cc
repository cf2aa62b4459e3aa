// drc-server: the hub between the operator console, the arms and the trainer.
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "common/lock_checks.h"
#include "common/scheduling.h"
#include "proto/convert.h"
#include "server/server.h"
#include "spdlog/spdlog.h"

int main(int argc, char** argv) {
  drc::common::TurnOffLockOrderChecks();  // before any thread starts (common/lock_checks.h)
  // A fixed mmap threshold: glibc otherwise raises it to the size of every large block freed
  // (gRPC's read buffers), after which such blocks come from the heap, fragment it and are
  // never returned. Measured with bench/server/fleet_bench --hours 6 (8 arms): RSS after each
  // hour-equivalent 39.0, 46.1, 50.1, 49.8, 50.3, 54.0 MiB without, 38.7, 40.3, 39.9, 39.9,
  // 41.1, 40.3 MiB with (issue 17); heaptrack's peak heap is flat (22-24 MiB) either way.
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
  drc::server::ServerOptions o;
  CLI::App app{
      "drc-server: routes operator corrections to arms, stores every step in SQLite, triggers "
      "retraining and rolls policies out.\nAuthentication is always on: every call carries "
      "`authorization: Bearer TOKEN` metadata with a token from --tokens. Stops cleanly on "
      "SIGTERM or SIGINT (streams closed, queued writes committed)."};
  app.add_option("--listen", o.listen, "host:port to serve gRPC on (port 0 = any free port)")
      ->capture_default_str();
  app.add_option("--db", o.db_path, "SQLite database file (created and migrated as needed)")
      ->required();
  app.add_option("--tokens", o.tokens_file,
                 "tokens file: one `ROLE TOKEN [NAME]` per line, roles operator, arm, trainer, "
                 "viewer, admin; `#` starts a comment")
      ->required();
  app.add_option("--tls-cert", o.tls_cert, "PEM server certificate (enables TLS)");
  app.add_option("--tls-key", o.tls_key, "PEM private key of --tls-cert");
  app.add_option("--tls-client-ca", o.tls_client_ca,
                 "PEM CA that client certificates must chain to (enables mutual TLS)");
  app.add_flag("--tls-bind-names", o.tls_bind_names,
               "under mutual TLS, accept a token with a NAME only from a client certificate whose "
               "common name or a subject alternative name is that NAME");
  app.add_option("--retrain-every", o.retrain_every,
                 "queue a training job (deployed on success) every N new corrected episodes of a "
                 "task; 0 = never")
      ->capture_default_str();
  app.add_option("--retrain-corrections", o.retraining.corrections,
                 "which corrections an automatic job trains on: per-task (each task's own: "
                 "harvest " +
                     drc::convert::CorrectionModeFor(drc::convert::kPerTaskCorrections, "harvest") +
                     ", wipe " +
                     drc::convert::CorrectionModeFor(drc::convert::kPerTaskCorrections, "wipe") +
                     ", other tasks " +
                     drc::convert::CorrectionModeFor(drc::convert::kPerTaskCorrections, "") +
                     ") or one mode for every task: " + drc::convert::CorrectionSelectionChoices() +
                     " (docs/policy.md)")
      ->capture_default_str();
  app.add_option("--retrain-exclude-before-press-steps", o.retraining.exclude_before_press_steps,
                 "an automatic job leaves out the policy's own steps among the N before each "
                 "press (drc-experiment --exclude-before-press-steps)")
      ->capture_default_str();
  app.add_option("--retrain-relabel-before-press-steps", o.retraining.relabel_before_press_steps,
                 "an automatic job relabels the policy's own steps among the N before each "
                 "press with the press's correction (drc-experiment --relabel-before-press-steps)")
      ->capture_default_str();
  app.add_option("--retrain-action-frame", o.retraining.action_frame,
                 "where the policy of an automatic job from scratch predicts its targets: "
                 "gripper or base (a warm start keeps its parent's)")
      ->capture_default_str();
  app.add_option("--retrain-epochs", o.retraining.epochs,
                 "epochs of an automatic job; 0 = the trainer's (500 warm-started, 1500 from "
                 "scratch)")
      ->capture_default_str();
  app.add_option("--retrain-from", o.retraining.from,
                 "an automatic job's parent: pretrained (the task's newest policy trained from "
                 "scratch, every update from it on all corrections so far: drc-experiment's "
                 "protocol) or newest")
      ->capture_default_str();
  app.add_option("--trainer", o.trainer_address,
                 "host:port of drc-policy's Trainer service; without it training calls fail "
                 "with FAILED_PRECONDITION");
  app.add_option("--trainer-token", o.trainer_token,
                 "bearer token the server presents to the trainer");
  app.add_option("--trainer-ca", o.trainer_ca,
                 "PEM CA of a TLS trainer (plaintext to the trainer without it)");
  app.add_option("--arm-dead-after-ms", o.dead_after_ms,
                 "close an arm's stream after this long without traffic from it (the arm holds "
                 "and reconnects); raise it for simulated lockstep fleets on a loaded machine")
      ->check(CLI::Range(int64_t{500}, int64_t{600000}))
      ->capture_default_str();
  app.add_option("--metrics", o.metrics_address,
                 "host:port for the Prometheus /metrics endpoint (off without it)");
  std::string images = "blob";
  app.add_option("--images", images,
                 "where recorded camera frames go: `blob` (in SQLite) or `files` (--image-dir)")
      ->check(CLI::IsMember({"blob", "files"}))
      ->capture_default_str();
  app.add_option("--image-dir", o.image_dir, "directory for --images files");
  app.add_option("--reader-threads", o.reader_threads, "threads serving database queries")
      ->capture_default_str();
  app.add_option("--view-period-ms", o.view_period_ms,
                 "period of the ArmsView sent to consoles (shorten it when the arms run simulated "
                 "time faster than the wall clock, so the operator sees them as often)")
      ->check(CLI::Range(int64_t{1}, int64_t{1000}))
      ->capture_default_str();
  app.add_option("--heap-trim-period-s", o.heap_trim_period_s,
                 "every this many seconds, return the pages of freed heap memory to the system, so "
                 "the resident size stays flat after bursts of traffic; each trim holds malloc's "
                 "locks for milliseconds, which costs input latency at large fleets (0 = never; "
                 "docs/deployment.md, \"Memory\")")
      ->check(CLI::Range(0, 3600))
      ->capture_default_str();
  int realtime_priority = 0;
  app.add_option("--realtime-priority", realtime_priority,
                 "SCHED_FIFO priority (1-98) of the threads that carry operator input and of those "
                 "holding locks it takes (gRPC's, the hub's, the store writer); database queries "
                 "stay at normal priority; 0 = normal scheduling for all (docs/deployment.md, "
                 "\"Real-time priority\")")
      ->check(CLI::Range(0, drc::common::kMaxRealtimePriority))
      ->capture_default_str();
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  // Before any thread starts, so that gRPC's threads inherit it.
  if (absl::Status status = drc::common::ApplyRealtimePriorityFlag(realtime_priority);
      !status.ok()) {
    std::fprintf(stderr, "drc-server: %s\n", std::string(status.message()).c_str());
    return 2;
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  o.images =
      images == "files" ? drc::storage::ImageStorage::kFiles : drc::storage::ImageStorage::kBlob;
  return drc::server::RunServer(o);
}
