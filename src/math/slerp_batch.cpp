// Batched slerp: two pairs at a time in vector registers, one polynomial path with no table and no
// branch, so that both lanes stay busy (one 128-bit register per value: SSE in the portable build,
// the same with VEX encoding in the native one). The scalar kernel in interpolation.hpp reads a
// table for its angle and sine; a table lookup cannot be vectorised without gathers, so this kernel
// uses polynomials throughout:
//   θ = 2·atan(s/(1+d)) with s = sin θ, d = cos θ (θ in [0, π/2] on the shortest arc), reduced
//   about π/8: atan(z) = π/8 + atan(w), w = (z − tan π/8)/(1 + z tan π/8), |w| ≤ tan π/8, which
//   folds into one division, w = (s − τ(1+d)) / ((1+d) + τ s); φ = tθ is reduced about π/4: φ' =
//   2t·atan(w) − (1 − t)·π/4 in [−π/4, π/4], and sin φ = (sin φ' + cos φ')/√2, cos φ = (cos φ' −
//   sin φ')/√2.
// The atan polynomial is a degree-9 (in w²) Chebyshev fit, max error 8.4e-17 on |w| ≤ tan π/8;
// sine and cosine are their Taylor series to degree 15 and 16 (truncation < 5e-17 on [−π/4, π/4]).
// Only the absolute error of the angle matters: the result is cos φ q0 + (sin φ / sin θ)(q1 − d
// q0), and q1 − d q0 has size sin θ, so an angle error ε moves the result by about ε.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "kinema/core/assert.hpp"
#include "kinema/math/interpolation.hpp"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

// Four-lane vectors are passed between the (inlined, file-local) helpers; without AVX GCC warns
// that such a value's calling convention differs between builds, which cannot matter inside one
// file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace kinema::math {
namespace {

constexpr std::size_t kLanes = 2;
using V = double __attribute__((vector_size(kLanes * sizeof(double))));
using Mask = std::int64_t __attribute__((vector_size(kLanes * sizeof(double))));

inline V splat(double x) { return V{x, x}; }

inline V vsqrt(V x) {
#if defined(__SSE2__)
  return reinterpret_cast<V>(_mm_sqrt_pd(reinterpret_cast<__m128d>(x)));
#else
  return V{std::sqrt(x[0]), std::sqrt(x[1])};
#endif
}

inline V select(Mask m, V a, V b) {
  return reinterpret_cast<V>((reinterpret_cast<Mask>(a) & m) | (reinterpret_cast<Mask>(b) & ~m));
}

inline V load(const double* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

inline void store(double* p, V v) { std::memcpy(p, &v, sizeof v); }

constexpr double kTanPiOver8 = 0.41421356237309504880;
constexpr double kPiOver4 = 0.78539816339744830962;
constexpr double kSqrtHalf = 0.70710678118654752440;

// atan(w) = w + w³·A(w²), |w| ≤ tan π/8.
constexpr std::array<double, 10> kAtan = {
    -0.33333333333333276, 0.19999999999909562, -0.14285714267378097, 0.11111109701714252,
    -0.09090854319808352, 0.07691082788550109, -0.06649872927673321, 0.05737766968731611,
    -0.04487652900178335, 0.022805004083152957};

// Polynomials by Estrin's scheme (pairs, then pairs of pairs): the same operations as Horner's rule
// but a dependency chain of log₂ N steps instead of N, which is what bounds this kernel.
inline V atan_tail(V x) {  // A(x), x = w²
  const V x2 = x * x, x4 = x2 * x2, x8 = x4 * x4;
  const V p01 = kAtan[0] + kAtan[1] * x, p23 = kAtan[2] + kAtan[3] * x;
  const V p45 = kAtan[4] + kAtan[5] * x, p67 = kAtan[6] + kAtan[7] * x;
  const V p89 = kAtan[8] + kAtan[9] * x;
  return (p01 + p23 * x2) + (p45 + p67 * x2) * x4 + p89 * x8;
}

// sin x and cos x for |x| ≤ π/4 (Taylor to x¹⁵ and x¹⁶).
inline void sincos_quarter(V x, V& sin_x, V& cos_x) {
  const V y = x * x, y2 = y * y, y4 = y2 * y2;
  // sin x = x − x·y·S(y), S = 1/3! − y/5! + y²/7! − … − y⁶/15!
  const V s01 = (1.0 / 6.0) - (1.0 / 120.0) * y, s23 = (1.0 / 5040.0) - (1.0 / 362880.0) * y;
  const V s45 = (1.0 / 39916800.0) - (1.0 / 6227020800.0) * y;
  const V s6 = splat(1.0 / 1307674368000.0);
  sin_x = x - (x * y) * ((s01 + s23 * y2) + (s45 + s6 * y2) * y4);
  // cos x = 1 − y/2 + y²·C(y), C = 1/4! − y/6! + y²/8! − … + y⁶/16!
  const V c01 = (1.0 / 24.0) - (1.0 / 720.0) * y, c23 = (1.0 / 40320.0) - (1.0 / 3628800.0) * y;
  const V c45 = (1.0 / 479001600.0) - (1.0 / 87178291200.0) * y;
  const V c6 = splat(1.0 / 20922789888000.0);
  cos_x = (1.0 - 0.5 * y) + y2 * ((c01 + c23 * y2) + (c45 + c6 * y2) * y4);
}

struct Block {
  V ax, ay, az, aw, cx, cy, cz, cw, t;
};

// What the first stage leaves for the second: the reduced angle tθ − π/4, cos θ, 1/sin θ (0 where
// sin θ underflows, and then t_fallback = t gives β = t), and the sign that puts q1 on q0's side.
struct Angle {
  V reduced, d, inv_s, t_fallback;
  Mask sign_bit;
};

// Stage 1, for t in [0, 1] and unit inputs (the caller routes other t to the scalar path).
[[gnu::always_inline]] inline Angle angle_stage(const Block& b) {
  const V raw = b.ax * b.cx + b.ay * b.cy + b.az * b.cz + b.aw * b.cw;
  const Mask sign_bit = reinterpret_cast<Mask>(raw) & Mask{INT64_MIN, INT64_MIN};
  const V d = reinterpret_cast<V>(reinterpret_cast<Mask>(raw) ^ sign_bit);  // cos θ = |raw|
  // sin θ from cos θ: 1 − d² loses relative accuracy for small θ, but only the angle's absolute
  // error reaches the result (see the top of the file), and that stays at the rounding level.
  const V one_plus_d = 1.0 + d;
  const V one_minus_d = 1.0 - d;
  const V s = vsqrt(select(one_minus_d > 0.0, one_minus_d, splat(0.0)) *
                    one_plus_d);  // d may exceed 1 by an ulp
  const Mask regular = s > 1e-300;
  const V w = (s - kTanPiOver8 * one_plus_d) / (one_plus_d + kTanPiOver8 * s);
  const V w2 = w * w;
  const V atan_w = w + (w * w2) * atan_tail(w2);                   // θ/2 − π/8
  return {.reduced = 2.0 * b.t * atan_w - (1.0 - b.t) * kPiOver4,  // tθ − π/4, θ = π/4 + 2 atan w
          .d = d,
          .inv_s = select(regular, 1.0 / select(regular, s, splat(1.0)), splat(0.0)),
          .t_fallback = select(regular, splat(0.0), b.t),
          .sign_bit = sign_bit};
}

// Stage 2: cos(tθ) q0 + sin(tθ)/sin θ (±q1 − cos θ q0).
[[gnu::always_inline]] inline void combine_stage(const Block& b, const Angle& g, V& ox, V& oy,
                                                 V& oz, V& ow) {
  V sin_r, cos_r;
  sincos_quarter(g.reduced, sin_r, cos_r);
  const V sin_phi = (sin_r + cos_r) * kSqrtHalf;
  const V cos_phi = (cos_r - sin_r) * kSqrtHalf;
  const V beta = sin_phi * g.inv_s + g.t_fallback;
  const V alpha = cos_phi - beta * g.d;
  const V signed_beta = reinterpret_cast<V>(reinterpret_cast<Mask>(beta) ^ g.sign_bit);
  ox = alpha * b.ax + signed_beta * b.cx;
  oy = alpha * b.ay + signed_beta * b.cy;
  oz = alpha * b.az + signed_beta * b.cz;
  ow = alpha * b.aw + signed_beta * b.cw;
}

// Lanes hold two pairs: the x, y, z, w rows come from the two quaternions' (x, y) and (z, w) halves
// by unpacking, so loads and stores stay whole vectors.
inline Block load_block(const Quat& a0, const Quat& a1, const Quat& c0, const Quat& c1, V t) {
  const V a0xy = load(a0.coeffs().data()), a0zw = load(a0.coeffs().data() + 2);
  const V a1xy = load(a1.coeffs().data()), a1zw = load(a1.coeffs().data() + 2);
  const V c0xy = load(c0.coeffs().data()), c0zw = load(c0.coeffs().data() + 2);
  const V c1xy = load(c1.coeffs().data()), c1zw = load(c1.coeffs().data() + 2);
  return {__builtin_shufflevector(a0xy, a1xy, 0, 2),
          __builtin_shufflevector(a0xy, a1xy, 1, 3),
          __builtin_shufflevector(a0zw, a1zw, 0, 2),
          __builtin_shufflevector(a0zw, a1zw, 1, 3),
          __builtin_shufflevector(c0xy, c1xy, 0, 2),
          __builtin_shufflevector(c0xy, c1xy, 1, 3),
          __builtin_shufflevector(c0zw, c1zw, 0, 2),
          __builtin_shufflevector(c0zw, c1zw, 1, 3),
          t};
}

inline void store_lane(Quat& q, V x, V y, V z, V w, int lane) {
  double* p = q.coeffs().data();
  if (lane == 0) {
    store(p, __builtin_shufflevector(x, y, 0, 2));
    store(p + 2, __builtin_shufflevector(z, w, 0, 2));
  } else {
    store(p, __builtin_shufflevector(x, y, 1, 3));
    store(p + 2, __builtin_shufflevector(z, w, 1, 3));
  }
}

inline bool in_unit_interval(double t) { return t >= 0.0 && t <= 1.0; }

// Pairs go through in chunks of kChunk blocks, each stage looping over the chunk: an iteration of
// either stage is short, so the processor overlaps several blocks' dependency chains (square root,
// division, two polynomials one after the other) instead of waiting on one. One loop doing both
// stages took 1.4× as long here (18 ns against 12.5 ns per pair; docs/PERFORMANCE.md).
constexpr std::size_t kChunk = 8;

template <class TimeAt>
void slerp_many(std::span<const Quat> q0, std::span<const Quat> q1, TimeAt time_at,
                std::span<Quat> out) {
  const std::size_t n = q0.size();
  for (std::size_t base = 0; base < n; base += kChunk * kLanes) {
    const std::size_t blocks = std::min(kChunk, (n - base + 1) / 2);
    Block block[kChunk];
    Angle angle[kChunk];
    for (std::size_t k = 0; k < blocks; ++k) {
      // A single last pair fills both lanes (same arithmetic as every other pair; stored once).
      const std::size_t i = base + 2 * k, j = i + 1 < n ? i + 1 : i;
      block[k] = load_block(q0[i], q0[j], q1[i], q1[j], V{time_at(i), time_at(j)});
    }
    for (std::size_t k = 0; k < blocks; ++k) angle[k] = angle_stage(block[k]);
    for (std::size_t k = 0; k < blocks; ++k) {
      V x, y, z, w;
      combine_stage(block[k], angle[k], x, y, z, w);
      for (int lane = 0; lane < 2; ++lane) {
        const std::size_t i = base + 2 * k + static_cast<std::size_t>(lane);
        if (i >= n) break;
        const double t = block[k].t[lane];
        if (in_unit_interval(t)) [[likely]] {
          store_lane(out[i], x, y, z, w, lane);
        } else {
          out[i] = slerp(q0[i], q1[i], t);  // extrapolation (or NaN t) on the scalar path
        }
      }
    }
  }
}

}  // namespace

void slerp(std::span<const Quat> q0, std::span<const Quat> q1, std::span<const double> t,
           std::span<Quat> out) noexcept {
  KINEMA_ASSERT(q0.size() == q1.size() && q0.size() == t.size() && q0.size() == out.size(),
                "batched slerp needs spans of one size");
  slerp_many(
      q0, q1, [t](std::size_t j) { return t[j]; }, out);
}

void slerp(std::span<const Quat> q0, std::span<const Quat> q1, double t,
           std::span<Quat> out) noexcept {
  KINEMA_ASSERT(q0.size() == q1.size() && q0.size() == out.size(),
                "batched slerp needs spans of one size");
  slerp_many(
      q0, q1, [t](std::size_t) { return t; }, out);
}

}  // namespace kinema::math
