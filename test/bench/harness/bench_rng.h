// Portable random numbers for the generators: mt19937_64's sequence is fixed by the standard, the
// distributions of <random> are not, so uniform and Gaussian draws are made here (generated maps
// and poses stay reproducible across standard libraries).
//
// Thread safety: thread-compatible; one Rng per thread.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace atlas::bench {

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }    // [lo, hi)
  double Gaussian() {  // Box-Muller, one value per call
    double u1 = Uniform();
    while (u1 <= 0.0) u1 = Uniform();
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace atlas::bench
