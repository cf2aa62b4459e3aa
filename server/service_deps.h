#ifndef DRC_SERVER_SERVICE_DEPS_H_
#define DRC_SERVER_SERVICE_DEPS_H_

// What the gRPC services share. Every pointer is borrowed and outlives the services.

#include <cstdint>
#include <functional>
#include <string>

#include "server/auth.h"
#include "server/hub.h"
#include "server/metrics.h"
#include "server/reader_pool.h"
#include "storage/writer.h"

namespace drc::server {

class TrainingManager;

struct ServiceDeps {
  const TokenTable* tokens = nullptr;
  Hub* hub = nullptr;
  storage::Writer* writer = nullptr;
  ReaderPool* readers = nullptr;
  Metrics* metrics = nullptr;
  TrainingManager* training = nullptr;
  std::function<int64_t()> clock;
};

}  // namespace drc::server

#endif  // DRC_SERVER_SERVICE_DEPS_H_
