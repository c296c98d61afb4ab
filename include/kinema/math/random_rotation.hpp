#pragma once
/// @file
/// Uniformly distributed random rotations (Shoemake 1992, "Uniform random rotations", Graphics
/// Gems III), from a small deterministic generator so results are identical on every platform.

#include <cstdint>

#include "kinema/math/types.hpp"

namespace kinema::math {

/// SplitMix64: a tiny, fast, portable 64-bit generator (Steele, Lea & Flood 2014). The standard
/// library's distributions are implementation-defined; this one is not.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) noexcept : state_(seed) {}
  /// Next 64 random bits.
  std::uint64_t next() noexcept;
  /// Uniform double in [0, 1) with 53 random bits.
  double uniform() noexcept;
  /// Uniform double in [lo, hi).
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t state_;
};

/// Shoemake's map from three uniforms u1, u2, u3 in [0, 1) to a uniformly distributed unit
/// quaternion.
[[nodiscard]] Quat quat_from_uniforms(double u1, double u2, double u3) noexcept;
/// A uniformly distributed random unit quaternion.
[[nodiscard]] Quat random_rotation(SplitMix64& rng) noexcept;

}  // namespace kinema::math
