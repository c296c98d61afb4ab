#pragma once
// Seeded draws of vectors in one order on every compiler, for test data. C++ leaves the order of a
// call's arguments unspecified (g++ right to left, clang left to right), so Vec3(u(rng), u(rng),
// u(rng)) gave different data per compiler. These draw the last coordinate first — g++'s order —
// so that the seeded test data stay what the tests were written against.

#include "kinema/math/types.hpp"

namespace kinema::test {

template <class Dist, class Rng>
math::Vec2 draw_vec2(Dist& d, Rng& rng) {
  const double y = d(rng);
  const double x = d(rng);
  return {x, y};
}

template <class Dist, class Rng>
math::Vec3 draw_vec3(Dist& d, Rng& rng) {
  const double z = d(rng);
  const double y = d(rng);
  const double x = d(rng);
  return {x, y, z};
}

}  // namespace kinema::test
