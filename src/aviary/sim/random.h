// A seeded random source whose draws are the same with every compiler and standard library
// (std::normal_distribution and friends are not specified bit for bit), so that one seed
// gives one simulated session everywhere.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace aviary {

class SimRandom {
 public:
  explicit SimRandom(std::uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n).
  std::uint64_t Index(std::uint64_t n) { return engine_() % n; }
  bool Bernoulli(double p) { return Uniform() < p; }
  // Standard normal (Box-Muller; one of the pair is discarded for simplicity).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  // Exponential with the given rate.
  double Exponential(double rate) { return -std::log(1.0 - Uniform()) / rate; }
  std::uint64_t Next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace aviary
