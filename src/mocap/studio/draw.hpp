#pragma once
// Seeded draws of 2-D vectors in one order on every compiler. C++ leaves the order of a call's
// arguments unspecified: g++ evaluated the studio's former Vec2(d(rng), d(rng)) right to left,
// clang left to right, so one seed gave two takes. These draw y first, then x — g++'s order — so
// that a seed still gives the takes it always gave, now on every compiler.

#include "kinema/math/types.hpp"

namespace kinema::mocap::detail {

template <class DistX, class DistY, class Rng>
math::Vec2 draw_vec2(DistX& dx, DistY& dy, Rng& rng) {
  const double y = dy(rng);
  const double x = dx(rng);
  return {x, y};
}

template <class Dist, class Rng>
math::Vec2 draw_vec2(Dist& d, Rng& rng) {
  return draw_vec2(d, d, rng);
}

}  // namespace kinema::mocap::detail
