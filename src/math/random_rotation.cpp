#include "kinema/math/random_rotation.hpp"

#include <cmath>

namespace kinema::math {

std::uint64_t SplitMix64::next() noexcept {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double SplitMix64::uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

Quat quat_from_uniforms(double u1, double u2, double u3) noexcept {
  const double a = std::sqrt(1.0 - u1);
  const double b = std::sqrt(u1);
  const double t2 = kTwoPi * u2;
  const double t3 = kTwoPi * u3;
  return {b * std::cos(t3), a * std::sin(t2), a * std::cos(t2), b * std::sin(t3)};
}

Quat random_rotation(SplitMix64& rng) noexcept {
  const double u1 = rng.uniform();
  const double u2 = rng.uniform();
  const double u3 = rng.uniform();
  return quat_from_uniforms(u1, u2, u3);
}

}  // namespace kinema::math
