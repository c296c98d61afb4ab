#include "kinema/path/arc_length.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace kinema::path {
namespace {

// 7-point Gauss–Legendre nodes and weights on [−1, 1] (exact for degree ≤ 13).
constexpr std::array<double, 7> kNodes{
    -0.9491079123427585, -0.7415311855993945, -0.4058451513773972, 0.0,
    0.4058451513773972,  0.7415311855993945,  0.9491079123427585};
constexpr std::array<double, 7> kWeights{0.1294849661688697, 0.2797053914892766, 0.3818300505051189,
                                         0.4179591836734694, 0.3818300505051189, 0.2797053914892766,
                                         0.1294849661688697};

}  // namespace

double ArcLength::integrate(double a, double b) const noexcept {
  const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
  double sum = 0.0;
  for (std::size_t i = 0; i < kNodes.size(); ++i)
    sum += kWeights[i] * speed(mid + half * kNodes[i]);
  return sum * half;
}

core::Result<ArcLength> ArcLength::build(const Curve& curve, const ArcLengthOptions& options) {
  if (!(options.tolerance >= 1e-15 && options.tolerance < 1.0)) {
    return core::invalid_argument(
        fmt::format("arc-length tolerance {} is outside [1e-15, 1)", options.tolerance));
  }
  ArcLength table(curve);
  table.tolerance_ = options.tolerance;
  std::vector<double> pieces{curve.u_min()};
  for (double b : curve.breaks()) pieces.push_back(b);
  pieces.push_back(curve.u_max());
  // A first estimate of the total fixes the absolute error budget.
  double estimate = 0.0;
  for (std::size_t i = 0; i + 1 < pieces.size(); ++i)
    estimate += table.integrate(pieces[i], pieces[i + 1]);
  const double domain = curve.u_max() - curve.u_min();
  const double budget = options.tolerance * std::max(estimate, 1e-300);
  bool exhausted = false;
  table.parameters_.push_back(curve.u_min());
  table.lengths_.push_back(0.0);
  struct Interval {
    double a, b, whole;
    int depth;
  };
  // A cap on the table keeps hostile or noisy curves (where the tolerance cannot be met) from
  // bisecting without end.
  constexpr std::size_t kMaxIntervals = std::size_t{1} << 16;
  for (std::size_t i = 0; i + 1 < pieces.size(); ++i) {
    if (table.parameters_.size() > 2 * kMaxIntervals) {
      exhausted = true;
      break;
    }
    // Depth-first, left to right, so accepted intervals arrive in order.
    std::vector<Interval> stack{
        {pieces[i], pieces[i + 1], table.integrate(pieces[i], pieces[i + 1]), 0}};
    while (!stack.empty()) {
      const Interval v = stack.back();
      stack.pop_back();
      const double mid = 0.5 * (v.a + v.b);
      const double left = table.integrate(v.a, mid), right = table.integrate(mid, v.b);
      const double share = budget * (v.b - v.a) / domain;
      const bool full = table.parameters_.size() > 2 * kMaxIntervals;
      if (std::abs(left + right - v.whole) <= share || v.depth >= options.max_depth || full) {
        exhausted = exhausted || v.depth >= options.max_depth || full;
        table.parameters_.push_back(mid);
        table.lengths_.push_back(table.lengths_.back() + left);
        table.parameters_.push_back(v.b);
        table.lengths_.push_back(table.lengths_.back() + right);
        continue;
      }
      stack.push_back({mid, v.b, right, v.depth + 1});
      stack.push_back({v.a, mid, left, v.depth + 1});
    }
  }
  if (exhausted) {
    return core::numerical_error(
        fmt::format("arc length did not reach relative accuracy {} within {} bisections "
                    "and 65536 intervals",
                    options.tolerance, options.max_depth));
  }
  return table;
}

double ArcLength::length_at(double u) const noexcept {
  u = std::clamp(u, parameters_.front(), parameters_.back());
  const auto it = std::upper_bound(parameters_.begin(), parameters_.end(), u);
  const std::size_t k =
      std::min(static_cast<std::size_t>(it - parameters_.begin()), parameters_.size() - 1) - 1;
  if (u == parameters_[k]) return lengths_[k];
  return lengths_[k] + integrate(parameters_[k], u);
}

double ArcLength::parameter_at(double s) const noexcept {
  s = std::clamp(s, 0.0, total());
  const auto it = std::lower_bound(lengths_.begin(), lengths_.end(), s);
  if (it == lengths_.begin()) return parameters_.front();
  const std::size_t k =
      static_cast<std::size_t>(it - lengths_.begin());  // lengths_[k−1] < s ≤ lengths_[k]
  double lo = parameters_[k - 1], hi = parameters_[k];
  const double s_lo = lengths_[k - 1], s_hi = lengths_[k];
  if (s == s_hi) return hi;
  // Newton on s(u) − s from the linear guess, kept inside the bracket (bisection otherwise).
  double u = lo + (hi - lo) * (s - s_lo) / (s_hi - s_lo);
  const double goal = tolerance_ * total() * 1e-3;
  for (int iteration = 0; iteration < 60; ++iteration) {
    const double f = s_lo + integrate(parameters_[k - 1], u) - s;
    if (std::abs(f) <= goal) break;
    if (f < 0.0)
      lo = u;
    else
      hi = u;
    const double v = speed(u);
    double next = v > 0.0 ? u - f / v : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (next == u) break;
    u = next;
  }
  return u;
}

std::vector<double> ArcLength::uniform_parameters(std::size_t n) const {
  std::vector<double> u;
  if (n < 2) n = 2;
  u.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    u.push_back(i + 1 == n
                    ? parameters_.back()
                    : parameter_at(total() * static_cast<double>(i) / static_cast<double>(n - 1)));
  }
  return u;
}

}  // namespace kinema::path
