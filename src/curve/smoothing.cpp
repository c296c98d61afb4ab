// Continuous-acceleration auto-handle smoothing, the rules of Blender 3.4's F-curves (the second
// handle pass of BKE_fcurve_handles_recalc): runs of free-moving auto keys, one tridiagonal system
// per run for the handle heights, the auto-clamped limits enforced by fixing and releasing
// unknowns, and the results written back into the handles.
//
// Notation (per run, positions p = 0 … m−1): dx[p], dy[p] are the time and value steps of the
// segment that ends at position p; l[p] = dx[p+1] / dx[p] is the ratio of the intervals around p;
// the unknown h[p] is the height of p's right handle above its key, and its left handle lies
// h[p] / l[p] below (the two handles are collinear, each a third of its interval long in time).
// Equating the second derivatives of the two Bézier segments at an interior position gives
//   l[p]² h[p−1] + 2 (l[p] + 1) h[p] + h[p+1] / l[p+1] = l[p]² dy[p] + dy[p+1],
// zero acceleration at a free end gives 2 h[0] + h[1] / l[1] = dy[1] (first) and
// l² h[m−2] + 2 l h[m−1] = l² dy[m−1] (last, l = 1), and a fixed end handle fixes its unknown.
#include "smoothing.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace kinema::curve::detail {
namespace {

using math::Vec2;

bool is_auto(HandleType h) noexcept {
  return h == HandleType::kAuto || h == HandleType::kAutoClamped;
}

bool is_solved_type(HandleType h) noexcept { return is_auto(h) || h == HandleType::kVector; }

bool has_clamped_handle(const Key& k) noexcept {
  return k.left_type == HandleType::kAutoClamped || k.right_type == HandleType::kAutoClamped;
}

// Rows lower[i]·x[i−1] + diag[i]·x[i] + upper[i]·x[i+1] = rhs[i], the indices wrapping around
// (lower[0] multiplies x[n−1] and upper[n−1] multiplies x[0]; both zero for an open system).
struct Tridiagonal {
  explicit Tridiagonal(std::size_t n) : lower(n, 0.0), diag(n, 0.0), upper(n, 0.0), rhs(n, 0.0) {}

  [[nodiscard]] std::size_t size() const noexcept { return diag.size(); }
  void set(std::size_t i, double a, double b, double c, double d) noexcept {
    lower[i] = a, diag[i] = b, upper[i] = c, rhs[i] = d;
  }
  void fix(std::size_t i, double value) noexcept { set(i, 0.0, 1.0, 0.0, value); }
  void copy_row(const Tridiagonal& from, std::size_t i) noexcept {
    set(i, from.lower[i], from.diag[i], from.upper[i], from.rhs[i]);
  }
  [[nodiscard]] double residual(const std::vector<double>& x, std::size_t i) const noexcept {
    const std::size_t n = size();
    return lower[i] * x[(i + n - 1) % n] + diag[i] * x[i] + upper[i] * x[(i + 1) % n] - rhs[i];
  }

  std::vector<double> lower, diag, upper, rhs;
};

// The open system (wrap-around coefficients ignored) with diagonal `diag` and right-hand side
// `rhs`, by forward elimination and back substitution (the Thomas algorithm). No pivoting: the
// systems here are diagonally dominant or have fixed rows.
void solve_open(const Tridiagonal& m, const std::vector<double>& diag,
                const std::vector<double>& rhs, std::vector<double>& x) {
  const std::size_t n = m.size();
  std::vector<double> upper(n);
  x.assign(n, 0.0);
  upper[0] = m.upper[0] / diag[0];
  x[0] = rhs[0] / diag[0];
  for (std::size_t i = 1; i < n; ++i) {
    const double pivot = diag[i] - m.lower[i] * upper[i - 1];
    upper[i] = m.upper[i] / pivot;
    x[i] = (rhs[i] - m.lower[i] * x[i - 1]) / pivot;
  }
  for (std::size_t i = n - 1; i-- > 0;) x[i] -= upper[i] * x[i + 1];
}

// The wrapped system: one or two unknowns directly, an open one by elimination, otherwise the
// open part with the corner couplings added back by the Sherman–Morrison formula. False when the
// solution is not finite.
bool solve_wrapped(const Tridiagonal& m, std::vector<double>& x) {
  const std::size_t n = m.size();
  if (n == 1) {
    x.assign(1, m.rhs[0] / (m.lower[0] + m.diag[0] + m.upper[0]));
  } else if (n == 2) {
    // x[−1] = x[1] and x[2] = x[0]: a 2 × 2 system.
    const double a = m.diag[0], b = m.lower[0] + m.upper[0];
    const double c = m.lower[1] + m.upper[1], d = m.diag[1];
    const double det = a * d - b * c;
    x.assign({(m.rhs[0] * d - b * m.rhs[1]) / det, (a * m.rhs[1] - c * m.rhs[0]) / det});
  } else if (m.lower[0] == 0.0 && m.upper[n - 1] == 0.0) {
    solve_open(m, m.diag, m.rhs, x);
  } else {
    // M = T + u vᵀ with u = (lower[0], 0, …, 0, upper[n−1]) and v = (1, 0, …, 0, 1): T is M
    // with the corners removed and the two corner diagonals reduced to compensate.
    std::vector<double> diag = m.diag;
    diag[0] -= m.lower[0];
    diag[n - 1] -= m.upper[n - 1];
    std::vector<double> u(n, 0.0), z;
    u[0] = m.lower[0];
    u[n - 1] = m.upper[n - 1];
    solve_open(m, diag, u, z);
    solve_open(m, diag, m.rhs, x);
    const double factor = (x[0] + x[n - 1]) / (1.0 + z[0] + z[n - 1]);
    for (std::size_t i = 0; i < n; ++i) x[i] -= factor * z[i];
  }
  return std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); });
}

// The system with each unknown kept in [low, high]: an unknown beyond a limit is fixed at it
// (those passing a non-zero limit first, if there are any), and a fixed one is released again
// (at most twice) when its own equation pulls it back inside. Blender's heuristic, so the same
// handles end up at their limits.
bool solve_with_limits(Tridiagonal m, const std::vector<double>& low,
                       const std::vector<double>& high, std::vector<double>& x) {
  const Tridiagonal original = m;
  const std::size_t n = m.size();
  std::vector<bool> fixed(n, false);
  std::vector<int> releases(n, 0);
  // Each round fixes or releases an unknown (at most three fixes and two releases each); the cap
  // only guards against a cycle the heuristic was not designed for.
  for (std::size_t round = 0; round < 6 * n + 6; ++round) {
    if (!solve_wrapped(m, x)) return false;
    bool beyond = false, fixed_now = false;
    for (const bool zero_too : {false, true}) {
      for (std::size_t i = 0; i < n; ++i) {
        if (x[i] >= low[i] && x[i] <= high[i]) continue;
        beyond = true;
        const double limit = x[i] > high[i] ? high[i] : low[i];
        if (limit != 0.0 || zero_too) {
          fixed[i] = true;
          m.fix(i, limit);
          fixed_now = true;
        }
      }
      if (!beyond || fixed_now) break;
    }
    if (fixed_now) continue;
    bool released = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (!fixed[i] || releases[i] >= 2) continue;
      const double pull = -original.residual(x, i) * original.diag[i];
      if ((pull > 0.0 && x[i] < high[i]) || (pull < 0.0 && x[i] > low[i])) {
        m.copy_row(original, i);
        fixed[i] = false;
        ++releases[i];
        released = true;
      }
    }
    if (!released) return true;
  }
  return true;
}

// Shortens a fixed end handle (offset from its key, time and value) that would overlap an
// opposite handle of a third of the interval, and returns the correction 1 − 3 · time / dx
// that its length adds to the neighbouring equation (0 for a handle a third long).
double fixed_handle_correction(Vec2& offset, double dx) {
  const double fit = dx / (offset.x() + dx / 3.0);
  if (fit < 1.0) offset *= fit;
  return 1.0 - 3.0 * offset.x() / dx;
}

// Sets the height of one handle (auto or vector only) `offset` above its key, re-points an
// aligned partner (keeping its length) or, at an end of the curve, mirrors an auto or vector
// partner through the key.
void write_handle(Key& key, bool right, double offset, bool curve_end) {
  const HandleType type = right ? key.right_type : key.left_type;
  const HandleType partner_type = right ? key.left_type : key.right_type;
  if (!is_solved_type(type)) return;
  Vec2& handle = right ? key.right_handle : key.left_handle;
  Vec2& partner = right ? key.left_handle : key.right_handle;
  const Vec2 point(key.time, key.value);
  handle.y() = key.value + offset;
  if (partner_type == HandleType::kAligned) {
    const double own = (partner - point).norm();
    const double length = (point - handle).norm();
    if (length > 0.0) partner = point + (point - handle) * (own / length);
  } else if (curve_end && is_solved_type(partner_type)) {
    partner = 2.0 * point - handle;
  }
}

// One run: positions 0 … count−1 from key `start`, passing from the last key to the first when
// the curve is cyclic (the last key and the first are then one point of the loop).
class Run {
 public:
  Run(std::span<Key> keys, const std::vector<bool>& held, std::size_t start, std::size_t count,
      bool cyclic)
      : keys_(keys), held_(held), start_(start), count_(count), n_(keys.size()), cyclic_(cyclic) {}

  void solve();

 private:
  // The key at position p seen from the segment before it (whose left handle it owns) and from
  // the segment after it (its right handle): different keys only at the cycle's seam.
  [[nodiscard]] std::size_t before(std::size_t p) const noexcept {
    const std::size_t i = start_ + p;
    return i < n_ ? i : i - (n_ - 1);
  }
  [[nodiscard]] std::size_t after(std::size_t p) const noexcept {
    const std::size_t i = before(p);
    return cyclic_ && i == n_ - 1 ? 0 : i;
  }

  std::span<Key> keys_;
  const std::vector<bool>& held_;
  std::size_t start_, count_, n_;
  bool cyclic_;
};

void Run::solve() {
  const std::size_t m = count_;
  if (m < 2) return;
  const bool full_cycle = start_ == 0 && m == n_ && cyclic_;
  Key& first = keys_[start_];
  const std::size_t last_index = before(m - 1);
  Key& last = keys_[last_index];
  const bool starts_curve = start_ == 0;
  const bool ends_curve = start_ + m == n_;
  // An end of the run is solved (zero acceleration) when its inner handle is a vector handle or
  // a free auto handle at an end of the curve; otherwise that handle stays and fixes its unknown.
  bool solve_first = first.right_type == HandleType::kVector ||
                     (starts_curve && is_auto(first.right_type) && !held_[start_]);
  bool solve_last = last.left_type == HandleType::kVector ||
                    (ends_curve && is_auto(last.left_type) && !held_[last_index]);
  if (m == 2 && !full_cycle && solve_first == solve_last) return;

  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> dx(m, nan), dy(m, nan), l(m, 1.0);
  for (std::size_t p = 1; p < m; ++p) {
    const std::size_t k = before(p);
    dx[p] = keys_[k].time - keys_[k - 1].time;
    dy[p] = keys_[k].value - keys_[k - 1].value;
  }
  if (full_cycle) {
    dx[0] = dx[m - 1];
    dy[0] = dy[m - 1];
    l[0] = l[m - 1] = dx[1] / dx[0];
  }
  for (std::size_t p = 1; p + 1 < m; ++p) l[p] = dx[p + 1] / dx[p];

  // Auto-clamped keys: a handle neither reverses its key's direction nor passes its neighbour.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> low(m, -inf), high(m, inf);
  const auto limit = [&](std::size_t p, double step, bool clamped) {
    if (!clamped) return;
    if (step >= 0.0) high[p] = std::min(high[p], step), low[p] = std::max(low[p], 0.0);
    if (step <= 0.0) high[p] = std::min(high[p], 0.0), low[p] = std::max(low[p], step);
  };
  const auto clamped = [&](std::size_t p) {
    return has_clamped_handle(keys_[before(p)]) || has_clamped_handle(keys_[after(p)]);
  };
  for (std::size_t p = 1; p < m; ++p) {
    limit(p - 1, dy[p], clamped(p - 1));
    limit(p, dy[p] * l[p], clamped(p));
  }

  const auto continuous = [&](Tridiagonal& system, std::size_t p) {
    system.set(p, l[p] * l[p], 2.0 * (l[p] + 1.0), 1.0 / l[p + 1], dy[p] * l[p] * l[p] + dy[p + 1]);
  };
  // A full cycle has one unknown fewer: the last position is the first.
  Tridiagonal system(full_cycle ? m - 1 : m);
  if (full_cycle) {
    low[0] = std::max(low[0], low[m - 1]);
    high[0] = std::min(high[0], high[m - 1]);
    low.pop_back();
    high.pop_back();
    solve_first = solve_last = true;
    continuous(system, 0);
  }
  double first_correction = 0.0, last_correction = 0.0;
  if (!full_cycle) {
    if (solve_first) {
      system.set(0, 0.0, 2.0, 1.0 / l[1], dy[1]);
    } else {
      Vec2 offset = first.right_handle - Vec2(first.time, first.value);
      first_correction = fixed_handle_correction(offset, dx[1]);
      system.fix(0, offset.y());
    }
    if (solve_last) {
      const double r = l[m - 1];
      system.set(m - 1, r * r, 2.0 * r, 0.0, dy[m - 1] * r * r);
    } else {
      Vec2 offset = Vec2(last.time, last.value) - last.left_handle;
      last_correction = fixed_handle_correction(offset, dx[m - 1]);
      system.fix(m - 1, offset.y());
    }
  }
  for (std::size_t p = 1; p + 1 < m; ++p) continuous(system, p);
  // A fixed end handle whose length in time is not a third of its interval changes the
  // neighbouring equation's diagonal.
  if (!full_cycle) {
    if (m > 2 || solve_last) system.diag[1] += l[1] * first_correction;
    if (m > 2 || solve_first) system.diag[m - 2] += last_correction;
  }

  std::vector<double> h;
  if (!solve_with_limits(system, low, high, h)) return;
  if (full_cycle) h.push_back(h[0]);
  for (std::size_t p = 1; p + 1 < m; ++p) {
    const std::size_t k = before(p);
    const bool seam = k == n_ - 1;
    write_handle(keys_[k], false, -h[p] / l[p], seam);
    write_handle(keys_[after(p)], true, h[p], seam);
  }
  if (solve_first) write_handle(first, true, h[0], starts_curve);
  if (solve_last) write_handle(last, false, -h[m - 1] / l[m - 1], ends_curve);
}

}  // namespace

void smooth_auto_handles(std::span<Key> keys, const std::vector<bool>& held, bool cyclic) {
  const std::size_t n = keys.size();
  if (n < 2) return;
  // Free-moving: auto on both sides and not held flat by the first pass.
  const auto free_moving = [&](std::size_t i) {
    return is_auto(keys[i].left_type) && is_auto(keys[i].right_type) && !held[i];
  };
  // A repeating curve is smoothed through the seam only when both end keys move freely.
  cyclic = cyclic && free_moving(0) && free_moving(n - 1);
  std::size_t start = 0;
  if (cyclic) {
    // Start at a key that ends runs, so that a run may wrap around the seam; with none, the
    // whole loop is one periodic system.
    for (std::size_t i = 1; i + 1 < n; ++i) {
      if (!free_moving(i)) {
        start = i;
        break;
      }
    }
    if (start == 0) {
      Run(keys, held, 0, n, true).solve();
      return;
    }
  }
  // Walk once around (or along) the curve; every key that does not move freely closes the run
  // before it and opens the next. On a cycle the last key is the first one, so it is skipped.
  std::size_t count = 1;
  std::size_t j = start;
  for (std::size_t step = 1; step < n; ++step) {
    j = cyclic && j + 2 == n ? 0 : j + 1;
    if (!free_moving(j)) {
      Run(keys, held, start, count + 1, cyclic).solve();
      start = j;
      count = 1;
    } else {
      ++count;
    }
  }
  if (count > 1) Run(keys, held, start, count, cyclic).solve();
}

}  // namespace kinema::curve::detail
