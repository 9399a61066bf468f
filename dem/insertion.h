// Non-overlapping random insertion of the grains into the gap between the plates, reproducible from
// the scene seed (the same seed gives the same packing on any machine: the random numbers come from
// a fixed 64-bit generator and a fixed mapping to [0, 1), not from std:: distributions).
#pragma once

#include <cstdint>

#include "dem/particles.h"
#include "dem/scene.h"

namespace gouge::dem {

/// SplitMix64: small, fast, and its stream is fixed by the seed alone.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  std::uint64_t state() const { return state_; }
  void set_state(std::uint64_t s) { state_ = s; }

 private:
  std::uint64_t state_;
};

struct InsertedLayer {
  Particles grains;
  double bottom_base_y = 0.0;  ///< valley level of the bottom plate, m
  double top_base_y = 0.0;     ///< valley level of the top plate, m
  std::uint64_t random_state = 0;
};

/// Places scene.count grains (per-class counts from the mass fractions) with no overlap, at rest, in
/// the gap of height box.ly between the tooth tips. Throws InputError if they do not fit.
InsertedLayer InsertGrains(const Scene& scene);

}  // namespace gouge::dem
