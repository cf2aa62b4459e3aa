#ifndef DRC_ARM_AGENT_SIM_RANDOM_H_
#define DRC_ARM_AGENT_SIM_RANDOM_H_

// Distributions written out by hand: std::uniform_real_distribution and friends are not
// specified bit-for-bit, so their output could change with the standard library. These depend
// only on std::mt19937_64, whose sequence the standard fixes.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace drc::arm::sim {

// Uniform in [0, 1) from the top 53 bits.
inline double Uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

inline double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * Uniform01(rng);
}

// Standard normal by Box-Muller (one of the pair; two draws per call).
inline double StandardNormal(std::mt19937_64& rng) {
  const double u1 = 1.0 - Uniform01(rng);  // (0, 1]
  const double u2 = Uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace drc::arm::sim

#endif  // DRC_ARM_AGENT_SIM_RANDOM_H_
