#include "arm_agent/sim/sim_params.h"

#include <string>

#include "absl/status/status.h"

namespace drc::arm::sim {

absl::StatusOr<Task> ParseTask(std::string_view name) {
  if (name == "harvest") return Task::kHarvest;
  if (name == "wipe") return Task::kWipe;
  return absl::InvalidArgumentError("unknown task \"" + std::string(name) + "\" (harvest or wipe)");
}

std::string_view TaskName(Task task) { return task == Task::kHarvest ? "harvest" : "wipe"; }

absl::StatusOr<FruitSpec> FindFruit(std::string_view name) {
  if (name.empty()) return kFruits[0];
  for (const FruitSpec& fruit : kFruits) {
    if (fruit.name == name) return fruit;
  }
  return absl::NotFoundError("unknown object \"" + std::string(name) +
                             "\" (raspberry, orange_tomato or green_tomato)");
}

}  // namespace drc::arm::sim
