#ifndef DRC_TESTS_FUZZ_FUZZ_SUPPORT_H_
#define DRC_TESTS_FUZZ_FUZZ_SUPPORT_H_

// What the libFuzzer targets of tests/fuzz share: a way to fail on a broken property, and the
// seed corpus each target writes for itself (`<fuzzer> -drc_write_seeds=DIR`, see
// run_fuzzer.sh), so the fuzzer starts from messages the real programs send.

#include <string>
#include <vector>

namespace drc::fuzz {

// A property the code promises does not hold for this input: prints it and aborts, so that
// libFuzzer reports the input as a crash and keeps it.
[[noreturn]] void Violated(const std::string& what);

// When argv has -drc_write_seeds=DIR: writes `seeds` there as seed-<i> files and exits 0.
// Otherwise does nothing. Call from LLVMFuzzerInitialize.
void MaybeWriteSeeds(int argc, char** argv, const std::vector<std::string>& seeds);

}  // namespace drc::fuzz

// Defines libFuzzer's LLVMFuzzerInitialize, which writes `seeds_function()` when asked to
// (MaybeWriteSeeds). One use per fuzzer, at file scope.
#define DRC_FUZZ_SEEDS(seeds_function)                            \
  extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {  \
    ::drc::fuzz::MaybeWriteSeeds(*argc, *argv, seeds_function()); \
    return 0;                                                     \
  }

#endif  // DRC_TESTS_FUZZ_FUZZ_SUPPORT_H_
