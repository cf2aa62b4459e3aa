#include "tests/fuzz/fuzz_support.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

namespace drc::fuzz {

void Violated(const std::string& what) {
  std::fprintf(stderr, "drc fuzz: property violated: %s\n", what.c_str());
  std::abort();
}

void MaybeWriteSeeds(int argc, char** argv, const std::vector<std::string>& seeds) {
  constexpr char kFlag[] = "-drc_write_seeds=";
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], kFlag, sizeof(kFlag) - 1) != 0) continue;
    const std::string dir = argv[i] + sizeof(kFlag) - 1;
    for (size_t s = 0; s < seeds.size(); ++s) {
      std::ofstream out(dir + "/seed-" + std::to_string(s), std::ios::binary);
      out << seeds[s];
      if (!out) {
        std::fprintf(stderr, "drc fuzz: cannot write seeds into %s\n", dir.c_str());
        std::exit(1);
      }
    }
    std::fprintf(stderr, "drc fuzz: wrote %zu seeds into %s\n", seeds.size(), dir.c_str());
    std::exit(0);
  }
}

}  // namespace drc::fuzz
