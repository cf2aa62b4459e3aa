// drc-policy-wrap: wraps a TorchScript module trained outside drc into a policy artifact and
// checks it exactly as an arm will (policy_service/torchscript_import.h). `drc-console policies
// import` runs it, so that the console itself need not load libtorch (half a second and about
// 100 MiB at every start); it can also be run by hand.
//
//   drc-policy-wrap MODULE.pt --spec MODULE.pt.json [--task TASK] --out ARTIFACT
//
// Exit status 0 when the artifact is written; otherwise 64 + the absl status code (e.g. 67
// for INVALID_ARGUMENT, 73 for FAILED_PRECONDITION) with the reason on stderr's last line.
#include <cstdio>
#include <fstream>
#include <string>

#include "CLI/CLI.hpp"
#include "absl/strings/str_cat.h"
#include "common/file.h"
#include "core/status_macros.h"
#include "policy_service/torchscript_import.h"

namespace {

constexpr int kStatusExitBase = 64;

using drc::common::ReadFileContents;

absl::Status Wrap(const std::string& module_path, const std::string& spec_path,
                  const std::string& task, const std::string& out_path) {
  DRC_ASSIGN_OR_RETURN(std::string module, ReadFileContents(module_path, "the TorchScript module"));
  DRC_ASSIGN_OR_RETURN(std::string spec, ReadFileContents(spec_path, "the import spec"));
  DRC_ASSIGN_OR_RETURN(std::string artifact, drc::policy::WrapTorchScript(module, spec, task));
  std::ofstream out(out_path, std::ios::binary | std::ios::trunc);
  out.write(artifact.data(), static_cast<std::streamsize>(artifact.size()));
  out.close();
  if (!out) return absl::InvalidArgumentError(absl::StrCat("cannot write ", out_path));
  return absl::OkStatus();
}

}  // namespace

int main(int argc, char** argv) {
  std::string module, spec, task, out;
  CLI::App app{"drc-policy-wrap: a TorchScript module as a checked drc policy artifact"};
  app.add_option("module", module, "the .pt file torch.jit.save wrote")->required();
  app.add_option("--spec", spec, "its import spec (JSON)")->required();
  app.add_option("--task", task, "the task (default: the spec's)");
  app.add_option("--out", out, "the artifact to write")->required();
  CLI11_PARSE(app, argc, argv);
  const absl::Status status = Wrap(module, spec, task, out);
  if (status.ok()) return 0;
  std::fprintf(stderr, "%s\n", std::string(status.message()).c_str());
  return kStatusExitBase + static_cast<int>(status.code());
}
