#ifndef DRC_OPERATOR_CONSOLE_EXPORT_H_
#define DRC_OPERATOR_CONSOLE_EXPORT_H_

// `drc-console episodes export`: recorded episodes out to a file other learners read (robomimic
// HDF5, operator_console/robomimic_writer.h, docs/export.md), streamed from the server's
// Episodes API one episode at a time.
//
// The file appears complete or not at all: it is written under a temporary name beside the
// target and renamed over it when every episode is in; on any error the temporary file is
// removed and the target left as it was.

#include <cstdint>
#include <ostream>
#include <string>

#include "absl/status/status.h"
#include "client/server_client.h"
#include "operator_console/commands.h"

namespace drc::console {

struct ExportFlags {
  // The same filters as `episodes list`; only ended episodes are exported.
  EpisodeFilterFlags filter;
  // "robomimic" (the only format so far).
  std::string format = "robomimic";
  std::string out_path;
  // Decode and store the camera frames the episodes were recorded with.
  bool images = false;
  // Only episodes whose outcome (the operator's mark, else the score) is at least this:
  // "success", "partial" or "failure" (= any); "" = any.
  std::string outcome_at_least;
  // Only episodes that started at or after / before these times (RFC 3339, e.g.
  // 2026-12-16T20:00:00Z); "" = no bound.
  std::string started_after;
  std::string started_before;
  // Episodes per ReadSteps call.
  int episodes_per_read = 32;
};

struct ExportSummary {
  int64_t episodes = 0;
  int64_t steps = 0;
  int64_t bytes = 0;
  double seconds = 0.0;
};

// Writes the selected episodes to flags.out_path. INVALID_ARGUMENT for a bad flag or an
// unwritable path (naming it), NOT_FOUND when nothing matches; the server's errors as they come.
absl::StatusOr<ExportSummary> ExportEpisodes(const client::ServerClient& client,
                                             const ExportFlags& flags);

// ExportEpisodes with a one-line (or, with json, JSON) summary on `out`.
absl::Status RunEpisodesExport(const client::ServerClient& client, const ExportFlags& flags,
                               bool json, std::ostream& out);

}  // namespace drc::console

#endif  // DRC_OPERATOR_CONSOLE_EXPORT_H_
