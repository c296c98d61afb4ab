#include "kinema/mocap/track/fill.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <utility>

#include <Eigen/Dense>

#include "kinema/math/rigid_transform.hpp"

namespace kinema::mocap {

std::string_view to_string(FillMethod method) noexcept {
  switch (method) {
    case FillMethod::kAuto:
      return "auto";
    case FillMethod::kLinear:
      return "linear";
    case FillMethod::kSpline:
      return "spline";
    case FillMethod::kPattern:
      return "pattern";
    case FillMethod::kRigid:
      return "rigid";
    case FillMethod::kPca:
      return "pca";
    case FillMethod::kNone:
      return "none";
  }
  return "none";
}

core::Result<FillMethod> parse_fill_method(std::string_view name) {
  for (FillMethod m : {FillMethod::kAuto, FillMethod::kLinear, FillMethod::kSpline,
                       FillMethod::kPattern, FillMethod::kRigid, FillMethod::kPca})
    if (name == to_string(m)) return m;
  return core::invalid_argument(
      fmt::format("unknown fill method '{}' (auto, linear, spline, pattern, rigid or pca)", name));
}

core::Result<void> FillOptions::validate() const {
  if (method == FillMethod::kNone)
    return core::invalid_argument("the fill method must not be 'none'");
  if (rigid_markers < 3)
    return core::invalid_argument(
        fmt::format("a rigid fill needs at least 3 markers, not {}", rigid_markers));
  if (!(rigid_max_distance_sd > 0.0 && std::isfinite(rigid_max_distance_sd)))
    return core::invalid_argument("rigid_max_distance_sd must be positive");
  if (!(pca_weight_distance > 0.0 && std::isfinite(pca_weight_distance)))
    return core::invalid_argument("pca_weight_distance must be positive");
  if (!(pca_variance > 0.0 && pca_variance <= 1.0))
    return core::invalid_argument(
        fmt::format("pca_variance must be in (0, 1], not {}", pca_variance));
  if (spline_min_context == 0 || spline_min_context > spline_context)
    return core::invalid_argument(
        fmt::format("spline_min_context must be 1 to spline_context ({}), not {}", spline_context,
                    spline_min_context));
  if (pca_min_frames < 2) return core::invalid_argument("pca_min_frames must be at least 2");
  if (spline_degree != 3 && spline_degree != 5)
    return core::invalid_argument(
        fmt::format("spline_degree must be 3 (cubic) or 5 (quintic), not {}", spline_degree));
  if (!(pca_ensemble_variance > 0.0 && pca_ensemble_variance <= 1.0))
    return core::invalid_argument(
        fmt::format("pca_ensemble_variance must be in (0, 1], not {}", pca_ensemble_variance));
  if (!(auto_interpolation_max_seconds >= 0.0 && std::isfinite(auto_interpolation_max_seconds)))
    return core::invalid_argument("auto_interpolation_max_seconds must be non-negative");
  if (!(pca_continue_error_max_seconds >= 0.0 && std::isfinite(pca_continue_error_max_seconds)) ||
      !(auto_pca_continue_error_max_seconds >= 0.0 &&
        std::isfinite(auto_pca_continue_error_max_seconds)))
    return core::invalid_argument("the PCA error continuation durations must be non-negative");
  if (!(auto_validation_margin > 0.0 && std::isfinite(auto_validation_margin)))
    return core::invalid_argument("auto_validation_margin must be positive");
  if (rigid_candidates < 3)
    return core::invalid_argument(
        fmt::format("rigid_candidates must be at least 3, not {}", rigid_candidates));
  if (!(auto_rigid_max_distance_sd > 0.0 && std::isfinite(auto_rigid_max_distance_sd)))
    return core::invalid_argument("auto_rigid_max_distance_sd must be positive");
  return core::ok();
}

std::size_t FillReport::filled_count() const noexcept {
  return static_cast<std::size_t>(
      std::count_if(gaps.begin(), gaps.end(), [](const GapFill& g) { return g.filled(); }));
}

std::size_t FillReport::count(FillMethod method) const noexcept {
  return static_cast<std::size_t>(std::count_if(
      gaps.begin(), gaps.end(), [method](const GapFill& g) { return g.method == method; }));
}

namespace {

using math::Vec3;

// The original samples and which are seen.
struct Source {
  const MarkerTrajectories& t;
  std::size_t markers;
  std::size_t frames;
  std::vector<char> seen;  // frame-major like positions
  [[nodiscard]] bool ok(std::size_t f, std::size_t m) const { return seen[f * markers + m] != 0; }
  [[nodiscard]] const Vec3& at(std::size_t f, std::size_t m) const { return t.at(f, m); }
  [[nodiscard]] bool seen_through(std::size_t m, std::size_t first, std::size_t end) const {
    for (std::size_t f = first; f < end; ++f)
      if (!ok(f, m)) return false;
    return true;
  }
};

// How another marker moves with the gap's marker: their distance's mean and standard deviation
// over the frames where both are seen.
struct Coupling {
  double mean = std::numeric_limits<double>::infinity();
  double sd = std::numeric_limits<double>::infinity();
  std::size_t frames = 0;
};

std::vector<Coupling> couplings_of(const Source& s, std::size_t m) {
  std::vector<Coupling> out(s.markers);
  // At most ~4000 frames sampled: the statistics need no more.
  const std::size_t stride = std::max<std::size_t>(1, s.frames / 4000);
  for (std::size_t d = 0; d < s.markers; ++d) {
    if (d == m) continue;
    double sum = 0.0;
    double sum2 = 0.0;
    std::size_t n = 0;
    for (std::size_t f = 0; f < s.frames; f += stride) {
      if (!s.ok(f, m) || !s.ok(f, d)) continue;
      const double dist = (s.at(f, m) - s.at(f, d)).norm();
      sum += dist;
      sum2 += dist * dist;
      ++n;
    }
    if (n < 2) continue;
    const double mean = sum / static_cast<double>(n);
    out[d] = {mean, std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - mean * mean)), n};
  }
  return out;
}

// One gap being filled: the marker, its frames [first, end) and the frames either side.
struct Job {
  std::size_t marker;
  std::size_t first;
  std::size_t end;
  bool has_before;  // frame first − 1 is seen
  bool has_after;   // frame end is seen
  [[nodiscard]] std::size_t bracket_first() const { return has_before ? first - 1 : first; }
  [[nodiscard]] std::size_t bracket_end() const { return has_after ? end + 1 : end; }
  [[nodiscard]] std::size_t size() const { return end - first; }
};

// Weight of the after side at frame f (0 at the frame before the gap, 1 at the frame after).
double blend(const Source& s, const Job& j, std::size_t f) {
  if (!j.has_before) return 1.0;
  if (!j.has_after) return 0.0;
  const double t0 = s.t.times[j.first - 1];
  const double t1 = s.t.times[j.end];
  return t1 > t0 ? (s.t.times[f] - t0) / (t1 - t0) : 0.5;
}

// Markers seen through the gap and the frames either side.
std::vector<std::size_t> donors_through(const Source& s, const Job& j) {
  std::vector<std::size_t> out;
  for (std::size_t d = 0; d < s.markers; ++d)
    if (d != j.marker && s.seen_through(d, j.bracket_first(), j.bracket_end())) out.push_back(d);
  return out;
}

using Fill = std::vector<Vec3>;  // one per gap frame

std::string fill_linear(const Source& s, const Job& j, Fill& out) {
  if (!j.has_before || !j.has_after) return "linear interpolation does not extrapolate";
  const Vec3& p0 = s.at(j.first - 1, j.marker);
  const Vec3& p1 = s.at(j.end, j.marker);
  for (std::size_t f = j.first; f < j.end; ++f) {
    const double u = blend(s, j, f);
    out[f - j.first] = (1.0 - u) * p0 + u * p1;
  }
  return {};
}

// Natural cubic spline through (x, y), evaluated at xs.
void natural_spline(const std::vector<double>& x, const std::vector<double>& y,
                    const std::vector<double>& xs, std::vector<double>& ys) {
  const std::size_t n = x.size();
  std::vector<double> h(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) h[i] = x[i + 1] - x[i];
  // Second derivatives m (m_0 = m_{n-1} = 0) by the tridiagonal (Thomas) solve.
  std::vector<double> m(n, 0.0);
  std::vector<double> c(n, 0.0);
  std::vector<double> d(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double a = h[i - 1];
    const double b = 2.0 * (h[i - 1] + h[i]);
    const double cc = h[i];
    const double rhs = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
    const double denom = b - a * c[i - 1];
    c[i] = cc / denom;
    d[i] = (rhs - a * d[i - 1]) / denom;
  }
  for (std::size_t i = n - 1; i-- > 1;) m[i] = d[i] - c[i] * m[i + 1];
  ys.resize(xs.size());
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const double v = xs[k];
    std::size_t i = 0;
    while (i + 2 < n && v > x[i + 1]) ++i;
    const double t0 = x[i + 1] - v;
    const double t1 = v - x[i];
    ys[k] = (m[i] * t0 * t0 * t0 + m[i + 1] * t1 * t1 * t1) / (6.0 * h[i]) +
            (y[i] / h[i] - m[i] * h[i] / 6.0) * t0 + (y[i + 1] / h[i] - m[i + 1] * h[i] / 6.0) * t1;
  }
}

// Natural quintic spline through (x, y) (third and fourth derivatives 0 at the ends; C⁴ at the
// knots), evaluated at xs: per interval a quintic in u = (t − xᵢ) / hᵢ, all coefficients from one
// dense solve (a fill's spline runs through at most 2 · spline_context samples).
void natural_quintic(const std::vector<double>& x, const std::vector<double>& y,
                     const std::vector<double>& xs, std::vector<double>& ys) {
  const std::size_t n = x.size();
  const std::size_t intervals = n - 1;
  const auto size = static_cast<Eigen::Index>(6 * intervals);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(size, size);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(size);
  // d^j/du^j of u^k at u = 1: k! / (k − j)!; at u = 0: j! when k = j.
  const auto falling = [](int k, int j) {
    double v = 1.0;
    for (int i = 0; i < j; ++i) v *= k - i;
    return v;
  };
  Eigen::Index row = 0;
  const auto col = [](std::size_t interval, int k) {
    return static_cast<Eigen::Index>(6 * interval) + k;
  };
  for (std::size_t i = 0; i < intervals; ++i) {
    a(row, col(i, 0)) = 1.0;
    b(row++) = y[i];
    for (int k = 0; k < 6; ++k) a(row, col(i, k)) = 1.0;
    b(row++) = y[i + 1];
  }
  for (std::size_t i = 0; i + 1 < intervals; ++i) {
    const double h0 = x[i + 1] - x[i];
    const double h1 = x[i + 2] - x[i + 1];
    for (int j = 1; j <= 4; ++j) {
      for (int k = j; k < 6; ++k) a(row, col(i, k)) = falling(k, j) / std::pow(h0, j);
      a(row, col(i + 1, j)) = -falling(j, j) / std::pow(h1, j);
      ++row;
    }
  }
  for (int j = 3; j <= 4; ++j) {
    a(row++, col(0, j)) = 1.0;
    for (int k = j; k < 6; ++k) a(row, col(intervals - 1, k)) = falling(k, j);
    ++row;
  }
  const Eigen::VectorXd c = a.partialPivLu().solve(b);
  ys.resize(xs.size());
  for (std::size_t q = 0; q < xs.size(); ++q) {
    std::size_t i = 0;
    while (i + 2 < n && xs[q] > x[i + 1]) ++i;
    const double u = (xs[q] - x[i]) / (x[i + 1] - x[i]);
    double v = 0.0;
    for (int k = 5; k >= 0; --k) v = v * u + c(col(i, k));
    ys[q] = v;
  }
}

std::string fill_spline(const Source& s, const Job& j, const FillOptions& o, Fill& out) {
  if (!j.has_before || !j.has_after) return "the spline does not extrapolate";
  std::vector<std::size_t> frames;
  for (std::size_t f = j.first; f > 0 && frames.size() < o.spline_context && s.ok(f - 1, j.marker);
       --f)
    frames.push_back(f - 1);
  const std::size_t before = frames.size();
  std::reverse(frames.begin(), frames.end());
  for (std::size_t f = j.end;
       f < s.frames && frames.size() - before < o.spline_context && s.ok(f, j.marker); ++f)
    frames.push_back(f);
  const std::size_t after = frames.size() - before;
  const std::size_t needed =
      std::max<std::size_t>(o.spline_min_context, o.spline_degree == 5 ? 3 : 1);
  if (before < needed || after < needed)
    return fmt::format("the spline needs {} seen frames each side ({} before, {} after)", needed,
                       before, after);
  std::vector<double> x;
  std::vector<double> xs;
  for (std::size_t f : frames) x.push_back(s.t.times[f]);
  for (std::size_t f = j.first; f < j.end; ++f) xs.push_back(s.t.times[f]);
  std::vector<double> y(frames.size());
  std::vector<double> ys;
  for (int axis = 0; axis < 3; ++axis) {
    for (std::size_t k = 0; k < frames.size(); ++k) y[k] = s.at(frames[k], j.marker)(axis);
    if (o.spline_degree == 5) {
      natural_quintic(x, y, xs, ys);
    } else {
      natural_spline(x, y, xs, ys);
    }
    for (std::size_t k = 0; k < xs.size(); ++k) out[k](axis) = ys[k];
  }
  return {};
}

// Subtracts the prediction's error at the frames either side, blended across the gap, so that the
// fill meets the marker's own samples (`at_before`, `at_after`: the predictions there).
void correct_ends(const Source& s, const Job& j, const Vec3& at_before, const Vec3& at_after,
                  Fill& out) {
  const Vec3 e0 = j.has_before ? Vec3(at_before - s.at(j.first - 1, j.marker)) : Vec3::Zero();
  const Vec3 e1 = j.has_after ? Vec3(at_after - s.at(j.end, j.marker)) : Vec3::Zero();
  const Vec3 only = j.has_before ? e0 : e1;
  for (std::size_t f = j.first; f < j.end; ++f) {
    const double u = blend(s, j, f);
    const Vec3 e = (j.has_before && j.has_after) ? Vec3((1.0 - u) * e0 + u * e1) : only;
    out[f - j.first] -= e;
  }
}

std::string fill_pattern(const Source& s, const Job& j, const std::vector<Coupling>& coupling,
                         Fill& out, std::vector<std::size_t>& used) {
  std::optional<std::size_t> best;
  for (std::size_t d : donors_through(s, j))
    if (coupling[d].frames >= 2 && (!best || coupling[d].sd < coupling[*best].sd)) best = d;
  if (!best) return "no other marker is seen through the gap";
  for (std::size_t f = j.first; f < j.end; ++f) out[f - j.first] = s.at(f, *best);
  const Vec3 at_before = j.has_before ? s.at(j.first - 1, *best) : Vec3::Zero();
  const Vec3 at_after = j.has_after ? s.at(j.end, *best) : Vec3::Zero();
  // The donor's path plus the blended offsets = the donor minus the blended (donor − marker).
  correct_ends(s, j, at_before, at_after, out);
  used = {*best};
  return {};
}

// The predicted error at the marker (position at `ref`) of a rigid fill from three markers:
// the rms of their distance s.d. times (1 + lever / spread), the lever the marker's distance
// from their centroid and the spread their rms distance from their best-fit line — three
// nearly collinear markers leave the rotation about their line to noise, which the lever
// magnifies.
double placement_error(const Source& s, std::size_t ref, std::size_t marker,
                       const std::size_t (&three)[3], const std::vector<Coupling>& coupling) {
  Vec3 centroid = Vec3::Zero();
  for (std::size_t d : three) centroid += s.at(ref, d);
  centroid /= 3.0;
  Eigen::Matrix3d centred;
  double sd2 = 0.0;
  for (int q = 0; q < 3; ++q) {
    centred.row(q) = (s.at(ref, three[q]) - centroid).transpose();
    sd2 += coupling[three[q]].sd * coupling[three[q]].sd;
  }
  // The second singular value: the spread across the best-fit line (√3 · rms distance).
  const double spread =
      Eigen::JacobiSVD<Eigen::Matrix3d>(centred).singularValues()(1) / std::sqrt(3.0);
  return std::sqrt(sd2 / 3.0) *
         (1.0 + (s.at(ref, marker) - centroid).norm() / std::max(spread, 1e-9));
}

// Of the first `pool` of `candidates` (sorted by their coupling's s.d.), the three of least
// placement_error.
std::vector<std::size_t> best_placed_three(const Source& s, std::size_t ref, std::size_t marker,
                                           const std::vector<std::size_t>& candidates,
                                           const std::vector<Coupling>& coupling,
                                           std::size_t pool) {
  const std::size_t n = std::min(pool, candidates.size());
  std::vector<std::size_t> out(
      candidates.begin(),
      candidates.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(3, n)));
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i0 = 0; i0 < n; ++i0) {
    for (std::size_t i1 = i0 + 1; i1 < n; ++i1) {
      for (std::size_t i2 = i1 + 1; i2 < n; ++i2) {
        const std::size_t three[3] = {candidates[i0], candidates[i1], candidates[i2]};
        const double error = placement_error(s, ref, marker, three, coupling);
        if (error < best) {
          best = error;
          out.assign(three, three + 3);
        }
      }
    }
  }
  return out;
}

std::string fill_rigid(const Source& s, const Job& j, const std::vector<Coupling>& coupling,
                       const FillOptions& o, Fill& out, std::vector<std::size_t>& used) {
  std::vector<std::size_t> candidates;
  for (std::size_t d : donors_through(s, j))
    if (coupling[d].frames >= 2 && coupling[d].sd <= o.rigid_max_distance_sd)
      candidates.push_back(d);
  std::sort(candidates.begin(), candidates.end(),
            [&](std::size_t a, std::size_t b) { return coupling[a].sd < coupling[b].sd; });
  if (candidates.size() < 3)
    return fmt::format(
        "{} marker(s) of the same segment (distance s.d. within {:g} mm) seen through the gap; "
        "a rigid fill needs 3",
        candidates.size(), o.rigid_max_distance_sd * 1000.0);
  const std::size_t ref = j.has_before ? j.first - 1 : j.end;
  if (o.rigid_markers == 3 && o.rigid_candidates > 3)
    candidates = best_placed_three(s, ref, j.marker, candidates, coupling, o.rigid_candidates);
  std::vector<std::size_t> chosen;
  std::vector<Vec3> a;
  std::vector<Vec3> b;
  bool degenerate = true;
  for (std::size_t d : candidates) {
    chosen.push_back(d);
    if (chosen.size() < std::min(o.rigid_markers, candidates.size())) continue;
    a.clear();
    for (std::size_t c : chosen) a.push_back(s.at(ref, c));
    degenerate = math::fit_rigid_transform(a, a).degenerate;
    if (!degenerate) break;
  }
  if (degenerate) return "the markers of the segment seen through the gap are collinear";
  std::vector<Vec3> before;
  std::vector<Vec3> after;
  for (std::size_t c : chosen) {
    if (j.has_before) before.push_back(s.at(j.first - 1, c));
    if (j.has_after) after.push_back(s.at(j.end, c));
  }
  std::vector<Vec3> now(chosen.size());
  for (std::size_t f = j.first; f < j.end; ++f) {
    for (std::size_t k = 0; k < chosen.size(); ++k) now[k] = s.at(f, chosen[k]);
    const double u = blend(s, j, f);
    Vec3 p = Vec3::Zero();
    if (j.has_before)
      p += (1.0 - u) *
           math::fit_rigid_transform(before, now).b_from_a.apply(s.at(j.first - 1, j.marker));
    if (j.has_after)
      p += u * math::fit_rigid_transform(after, now).b_from_a.apply(s.at(j.end, j.marker));
    out[f - j.first] = p;
  }
  used = chosen;
  return {};
}

// `continued` (optional): also the fill with the error continued (as if the gap were shorter
// than pca_continue_error_max_seconds), from the same model.
std::string fill_pca_once(const Source& s, const Job& j, const std::vector<Coupling>& coupling,
                          const FillOptions& o, double variance, double weight_distance, Fill& out,
                          std::vector<std::size_t>& used, Fill* continued_out) {
  std::vector<std::size_t> candidates;
  for (std::size_t d : donors_through(s, j))
    if (coupling[d].frames >= 2) candidates.push_back(d);
  std::sort(candidates.begin(), candidates.end(),
            [&](std::size_t a, std::size_t b) { return coupling[a].mean < coupling[b].mean; });
  if (candidates.empty()) return "no other marker is seen through the gap";
  // Training frames: the marker and every chosen donor seen (nearest donors first; a donor that
  // would leave fewer than pca_min_frames is left out).
  const std::size_t w0 = o.pca_window == 0 || j.first < o.pca_window ? 0 : j.first - o.pca_window;
  const std::size_t w1 = o.pca_window == 0 ? s.frames : std::min(s.frames, j.end + o.pca_window);
  std::vector<std::size_t> train;
  for (std::size_t f = w0; f < w1; ++f)
    if (s.ok(f, j.marker)) train.push_back(f);
  std::vector<std::size_t> chosen;
  std::vector<std::size_t> next;
  for (std::size_t d : candidates) {
    next.clear();
    for (std::size_t f : train)
      if (s.ok(f, d)) next.push_back(f);
    if (next.size() < o.pca_min_frames) continue;
    chosen.push_back(d);
    train.swap(next);
  }
  if (chosen.empty())
    return fmt::format("fewer than {} frames where the marker and a donor are both seen",
                       o.pca_min_frames);
  // Evenly spaced training frames beyond pca_max_frames: the covariance needs no more, and its
  // cost grows with them.
  if (o.pca_max_frames > 0 && train.size() > o.pca_max_frames) {
    std::vector<std::size_t> spaced;
    for (std::size_t i = 0; i < o.pca_max_frames; ++i)
      spaced.push_back(train[i * train.size() / o.pca_max_frames]);
    train.swap(spaced);
  }
  const auto k = static_cast<Eigen::Index>(chosen.size());
  const Eigen::Index cols = 3 * k + 3;
  const auto rows = static_cast<Eigen::Index>(train.size());
  // Each frame in a frame that moves with the marker's neighbourhood: the rigid motion taking the
  // donors most rigidly coupled to the marker onto their place in a reference frame. What is
  // left to the components is posture, not the whole body's turning (which no linear model
  // follows through a turn or a flip).
  std::vector<std::size_t> align;
  if (o.pca_local_frame) {
    align = chosen;
    std::sort(align.begin(), align.end(),
              [&](std::size_t a, std::size_t b) { return coupling[a].sd < coupling[b].sd; });
    // Three at least; more only while about as rigidly coupled as the third (1 mm of slack).
    std::size_t keep = std::min(align.size(), o.pca_align_markers);
    for (std::size_t i = 3; i < keep; ++i) {
      if (coupling[align[i]].sd > 1.5 * coupling[align[2]].sd + 0.001) {
        keep = i;
        break;
      }
    }
    align.resize(keep);
    if (align.size() < 3) align.clear();
  }
  const std::size_t reference = j.has_before ? j.first - 1 : j.end;
  std::vector<Vec3> align_ref;
  for (std::size_t c : align) align_ref.push_back(s.at(reference, c));
  if (!align.empty() && math::fit_rigid_transform(align_ref, align_ref).degenerate) {
    align.clear();
    align_ref.clear();
  }
  std::vector<Vec3> align_now(align.size());
  const auto local_from_world = [&](std::size_t f) {
    if (align.empty()) return math::RigidTransform::identity();
    for (std::size_t c = 0; c < align.size(); ++c) align_now[c] = s.at(f, align[c]);
    return math::fit_rigid_transform(align_now, align_ref).b_from_a;
  };
  // Column weights: a donor near the marker counts more (Gløersen & Federolf's weighting).
  const double nearest = coupling[chosen.front()].mean;
  Eigen::VectorXd weight(cols);
  for (Eigen::Index c = 0; c < k; ++c) {
    const double excess =
        (coupling[chosen[static_cast<std::size_t>(c)]].mean - nearest) / weight_distance;
    weight.segment<3>(3 * c).setConstant(std::exp(-excess * excess));
  }
  weight.tail<3>().setOnes();
  const auto row_of = [&](std::size_t f, const math::RigidTransform& local,
                          Eigen::Ref<Eigen::VectorXd> r) {
    for (Eigen::Index c = 0; c < k; ++c)
      r.segment<3>(3 * c) = local.apply(s.at(f, chosen[static_cast<std::size_t>(c)]));
    r.tail<3>() = local.apply(s.at(f, j.marker));
  };
  Eigen::MatrixXd x(rows, cols);
  Eigen::VectorXd r(cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const std::size_t f = train[static_cast<std::size_t>(i)];
    row_of(f, local_from_world(f), r);
    x.row(i) = r.transpose();
  }
  const Eigen::Index used_rows = x.rows();
  const Eigen::RowVectorXd mean = x.colwise().mean();
  x.rowwise() -= mean;
  x = x * weight.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(x.transpose() * x);
  // Components by decreasing variance; keep those explaining pca_variance, fewer than the donor
  // coordinates so that the donors determine the scores.
  const Eigen::VectorXd values = eig.eigenvalues().reverse();
  const Eigen::MatrixXd vectors = eig.eigenvectors().rowwise().reverse();
  const double total = std::max(values.sum(), std::numeric_limits<double>::min());
  Eigen::Index kept = 0;
  double explained = 0.0;
  // At most a quarter as many components as training frames: on a short take the regression
  // would otherwise fit the noise of its few frames.
  const Eigen::Index most = std::max<Eigen::Index>(1, std::min<Eigen::Index>(3 * k, used_rows / 4));
  while (kept < most && explained < variance * total) explained += values(kept++);
  kept = std::max<Eigen::Index>(kept, 1);
  const Eigen::MatrixXd basis_donors = vectors.topLeftCorner(3 * k, kept);
  const Eigen::MatrixXd basis_marker = vectors.block(3 * k, 0, 3, kept);
  const auto solver = basis_donors.colPivHouseholderQr();
  const auto predict = [&](std::size_t f) {
    const math::RigidTransform local = local_from_world(f);
    row_of(f, local, r);
    const Eigen::VectorXd z =
        ((r.transpose() - mean).transpose().array() * weight.array()).matrix();
    const Eigen::VectorXd scores = solver.solve(z.head(3 * k));
    return Vec3(basis_marker * scores + mean.tail<3>().transpose());
  };
  // The prediction's error at the frames either side, in the local frame (where the model's
  // error follows the segment as it turns), blended across the gap and subtracted there.
  const auto local_error = [&](std::size_t f) {
    return Vec3(predict(f) - local_from_world(f).apply(s.at(f, j.marker)));
  };
  const Vec3 e0 = j.has_before ? local_error(j.first - 1) : Vec3::Zero();
  const Vec3 e1 = j.has_after ? local_error(j.end) : Vec3::Zero();
  Fill continued;
  const double duration = static_cast<double>(j.size()) / s.t.frame_rate;
  const bool continue_here = duration <= o.pca_continue_error_max_seconds + 1e-9;
  if (j.has_before && j.has_after && (continue_here || continued_out != nullptr)) {
    // A short gap: the error continued across it by a natural cubic spline through its values
    // at up to spline_context frames each side (where the marker and the donors are seen).
    const auto usable = [&](std::size_t f) {
      if (!s.ok(f, j.marker)) return false;
      for (std::size_t d : chosen)
        if (!s.ok(f, d)) return false;
      return true;
    };
    std::vector<std::size_t> frames;
    for (std::size_t f = j.first; f > 0 && frames.size() < o.spline_context && usable(f - 1); --f)
      frames.push_back(f - 1);
    const std::size_t before = frames.size();
    std::reverse(frames.begin(), frames.end());
    for (std::size_t f = j.end;
         f < s.frames && frames.size() - before < o.spline_context && usable(f); ++f)
      frames.push_back(f);
    if (before >= 2 && frames.size() - before >= 2) {
      std::vector<double> times;
      std::vector<double> xs;
      std::vector<Vec3> errors;
      for (std::size_t f : frames) {
        times.push_back(s.t.times[f]);
        errors.push_back(local_error(f));
      }
      for (std::size_t f = j.first; f < j.end; ++f) xs.push_back(s.t.times[f]);
      std::vector<double> y(frames.size());
      std::vector<double> ys;
      continued.assign(j.size(), Vec3::Zero());
      for (int axis = 0; axis < 3; ++axis) {
        for (std::size_t i = 0; i < frames.size(); ++i) y[i] = errors[i](axis);
        natural_spline(times, y, xs, ys);
        for (std::size_t i = 0; i < xs.size(); ++i) continued[i](axis) = ys[i];
      }
    }
  }
  for (std::size_t f = j.first; f < j.end; ++f) {
    const double u = blend(s, j, f);
    const Vec3 linear = !j.has_after ? e0 : !j.has_before ? e1 : Vec3((1.0 - u) * e0 + u * e1);
    const Vec3 spline = continued.empty() ? linear : continued[f - j.first];
    const math::RigidTransform world_from_local = local_from_world(f).inverse();
    const Vec3 p = predict(f);
    out[f - j.first] = world_from_local.apply(Vec3(p - (continue_here ? spline : linear)));
    if (continued_out != nullptr)
      (*continued_out)[f - j.first] = world_from_local.apply(Vec3(p - spline));
  }
  used = chosen;
  return {};
}

// Gløersen & Federolf's distance-weighted model averaged with an unweighted one that keeps more
// components: their errors are partly independent, and the average beat either on every real
// capture measured (docs/mocap.md).
std::string fill_pca(const Source& s, const Job& j, const std::vector<Coupling>& coupling,
                     const FillOptions& o, Fill& out, std::vector<std::size_t>& used,
                     Fill* continued) {
  std::string why =
      fill_pca_once(s, j, coupling, o, o.pca_variance, o.pca_weight_distance, out, used, continued);
  if (!why.empty() || !o.pca_ensemble) return why;
  Fill second(out.size());
  Fill second_continued(continued != nullptr ? out.size() : 0);
  std::vector<std::size_t> used_second;
  if (!fill_pca_once(s, j, coupling, o, o.pca_ensemble_variance,
                     std::numeric_limits<double>::infinity(), second, used_second,
                     continued != nullptr ? &second_continued : nullptr)
           .empty())
    return {};
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = 0.5 * (out[i] + second[i]);
  if (continued != nullptr)
    for (std::size_t i = 0; i < out.size(); ++i)
      (*continued)[i] = 0.5 * ((*continued)[i] + second_continued[i]);
  return {};
}

// `continued` (optional, PCA only): also PCA's fill with its error continued.
std::string fill_with(FillMethod method, const Source& s, const Job& j,
                      const std::vector<Coupling>& coupling, const FillOptions& o, Fill& out,
                      std::vector<std::size_t>& used, Fill* continued = nullptr) {
  switch (method) {
    case FillMethod::kLinear:
      return fill_linear(s, j, out);
    case FillMethod::kSpline:
      return fill_spline(s, j, o, out);
    case FillMethod::kPattern:
      return fill_pattern(s, j, coupling, out, used);
    case FillMethod::kRigid:
      return fill_rigid(s, j, coupling, o, out, used);
    case FillMethod::kPca:
      return fill_pca(s, j, coupling, o, out, used, continued);
    case FillMethod::kAuto:
    case FillMethod::kNone:
      break;
  }
  return "no method";
}

// The fills of `method` on stretches of the marker's own samples beside the gap, hidden as if
// they were a gap of the same length (auto_validation_windows before it and after it, where the
// marker is seen long enough), in `fills`, and the samples hidden in `truth`; false when the
// method fails on one of them. `continued` (optional, PCA only): PCA's fills with the error
// continued.
bool validation_fills(FillMethod method, Source& s, const Job& j,
                      const std::vector<Coupling>& coupling, const FillOptions& o, Fill& fills,
                      Fill& truth, Fill* continued = nullptr) {
  const std::size_t length = j.size();
  std::vector<std::pair<std::size_t, std::size_t>> windows;
  for (std::size_t w = 0; w < o.auto_validation_windows; ++w) {
    const std::size_t offset = 2 + w * (length + 2);
    if (j.has_before && j.first >= length + offset + 2)
      windows.emplace_back(j.first - 1 - offset - length, j.first - 1 - offset);
    if (j.has_after && j.end + 1 + offset + length + 1 <= s.frames)
      windows.emplace_back(j.end + 1 + offset, j.end + 1 + offset + length);
  }
  fills.clear();
  truth.clear();
  if (continued != nullptr) continued->clear();
  Fill out(length);
  Fill out_continued(continued != nullptr ? length : 0);
  for (const auto& [first, end] : windows) {
    if (!s.seen_through(j.marker, first - 1, end + 1)) continue;
    for (std::size_t f = first; f < end; ++f) s.seen[f * s.markers + j.marker] = 0;
    std::vector<std::size_t> used;
    const std::string why = fill_with(method, s, Job{j.marker, first, end, true, true}, coupling, o,
                                      out, used, continued != nullptr ? &out_continued : nullptr);
    for (std::size_t f = first; f < end; ++f) s.seen[f * s.markers + j.marker] = 1;
    if (!why.empty()) return false;
    for (std::size_t f = first; f < end; ++f) {
      fills.push_back(out[f - first]);
      truth.push_back(s.at(f, j.marker));
      if (continued != nullptr) continued->push_back(out_continued[f - first]);
    }
  }
  return true;
}

// Mean distance (metres) between the fills and the truth, `weight` · a + (1 − weight) · b.
double blend_error(const Fill& a, const Fill& b, double weight, const Fill& truth) {
  double sum = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i)
    sum += (weight * a[i] + (1.0 - weight) * b[i] - truth[i]).norm();
  return truth.empty() ? std::numeric_limits<double>::quiet_NaN()
                       : sum / static_cast<double>(truth.size());
}

// A method's fill of the gap and of the validation stretches.
struct Candidate {
  FillMethod method = FillMethod::kNone;
  double error = std::numeric_limits<double>::max();  // on the stretches (max: not validated)
  Fill fill{};
  Fill stretches{};
  std::vector<std::size_t> donors{};
};

}  // namespace

core::Result<FillReport> fill_gaps(MarkerTrajectories& trajectories, const FillOptions& options) {
  if (auto v = options.validate(); !v) return v.error();
  if (auto v = trajectories.validate(); !v) return v.error();
  const MarkerTrajectories original = trajectories;
  Source s{original, original.markers.size(), original.frame_count(), {}};
  s.seen.resize(original.positions.size());
  for (std::size_t i = 0; i < original.positions.size(); ++i)
    s.seen[i] = is_valid_sample(original.positions[i]) ? 1 : 0;
  FillReport report;
  for (std::size_t m = 0; m < s.markers; ++m) {
    const std::vector<Gap> gaps = gaps_of(original, m);
    if (gaps.empty()) continue;
    const std::vector<Coupling> coupling = couplings_of(s, m);
    for (const Gap& gap : gaps) {
      GapFill entry{.marker = m, .gap = gap};
      const Job job{m, gap.frames.first, gap.frames.end, !gap.at_start, !gap.at_end};
      if (gap.at_start && gap.at_end) {
        entry.reason = "the marker is never seen";
      } else if (options.max_gap > 0 && gap.frames.size() > options.max_gap) {
        entry.reason = fmt::format("{} frames: longer than the longest gap filled ({} frames)",
                                   gap.frames.size(), options.max_gap);
      } else if (!gap.interior() && !options.extrapolate) {
        entry.reason = gap.at_start ? "before the marker's first sample (no extrapolation)"
                                    : "after the marker's last sample (no extrapolation)";
      } else {
        std::vector<FillMethod> order;
        const bool choose = options.method == FillMethod::kAuto &&
                            static_cast<double>(gap.frames.size()) >
                                options.auto_interpolation_max_seconds * original.frame_rate + 1e-9;
        if (options.method != FillMethod::kAuto) {
          order = {options.method};
        } else if (!choose) {
          order = {FillMethod::kSpline, FillMethod::kLinear, FillMethod::kPca};
        } else {
          order = {FillMethod::kPca, FillMethod::kRigid, FillMethod::kSpline, FillMethod::kPattern,
                   FillMethod::kLinear};
        }
        FillOptions used_options = options;
        if (choose) used_options.rigid_max_distance_sd = options.auto_rigid_max_distance_sd;
        std::vector<Candidate> candidates;
        Fill truth;  // the samples hidden by the validation
        std::vector<std::string> reasons;
        std::size_t chosen = 0;
        const std::size_t all_stretches = 2 * options.auto_validation_windows * job.size();
        // auto, long gap up to auto_pca_continue_error_max_seconds: PCA twice, its error
        // beside the gap blended linearly and continued by a spline (one model for both).
        const double duration = static_cast<double>(job.size()) / original.frame_rate;
        const bool pca_twice = choose && options.auto_validate &&
                               duration <= options.auto_pca_continue_error_max_seconds + 1e-9 &&
                               duration > options.pca_continue_error_max_seconds + 1e-9;
        // A later method must beat the earlier choice clearly: the four stretches tried are a
        // small sample, and on the real captures measured a close call was noise.
        const auto consider = [&](Candidate&& c) {
          candidates.push_back(std::move(c));
          if (candidates.size() > 1 &&
              candidates.back().error < options.auto_validation_margin * candidates[chosen].error)
            chosen = candidates.size() - 1;
        };
        for (FillMethod method : order) {
          const bool twice = pca_twice && method == FillMethod::kPca;
          Candidate c{method, 0.0, Fill(job.size()), {}, {}};
          Candidate continued{method, 0.0, Fill(twice ? job.size() : 0), {}, {}};
          std::string why = fill_with(method, s, job, coupling, used_options, c.fill, c.donors,
                                      twice ? &continued.fill : nullptr);
          if (!why.empty()) {
            reasons.push_back(fmt::format("{}: {}", to_string(method), why));
            continue;
          }
          // auto, long gap: the method that did best on the marker's own samples beside the gap
          // (the first that applies when none could be tried there, or too few stretches).
          if (choose && options.auto_validate) {
            Fill hidden;
            c.error = std::numeric_limits<double>::max();
            continued.error = c.error;
            if (validation_fills(method, s, job, coupling, used_options, c.stretches, hidden,
                                 twice ? &continued.stretches : nullptr) &&
                hidden.size() >= options.auto_validation_min_stretches * job.size() &&
                !hidden.empty()) {
              c.error = blend_error(c.stretches, c.stretches, 1.0, hidden);
              if (twice)
                continued.error =
                    blend_error(continued.stretches, continued.stretches, 1.0, hidden);
              if (truth.empty()) truth = hidden;
            }
            if (!std::isfinite(c.error)) c.error = std::numeric_limits<double>::max();
            if (!std::isfinite(continued.error))
              continued.error = std::numeric_limits<double>::max();
          }
          if (twice) continued.donors = c.donors;
          consider(std::move(c));
          if (twice) consider(std::move(continued));
          if (!choose || !options.auto_validate) break;
        }
        if (!candidates.empty()) {
          Candidate& pick = candidates[chosen];
          entry.method = pick.method;
          Fill out = pick.fill;
          entry.donors = pick.donors;
          // The blend of the two that validated best on every stretch, when it does better there
          // than the choice.
          std::vector<const Candidate*> full;
          for (const Candidate& c : candidates)
            if (c.error < std::numeric_limits<double>::max() &&
                c.stretches.size() == all_stretches && truth.size() == all_stretches)
              full.push_back(&c);
          std::stable_sort(full.begin(), full.end(), [](const Candidate* x, const Candidate* y) {
            return x->error < y->error;
          });
          if (choose && options.auto_validate && options.auto_blend && full.size() >= 2) {
            const Candidate& a = *full[0];
            const Candidate& b = *full[1];
            double best_weight = 1.0;
            double best_error = a.error;
            for (int tenths = 0; tenths < 10; ++tenths) {
              const double w = 0.1 * tenths;
              const double e = blend_error(a.stretches, b.stretches, w, truth);
              if (e < best_error) {
                best_error = e;
                best_weight = w;
              }
            }
            if (best_weight < 1.0 && best_error < pick.error) {
              for (std::size_t i = 0; i < out.size(); ++i)
                out[i] = best_weight * a.fill[i] + (1.0 - best_weight) * b.fill[i];
              entry.method = a.method;
              entry.blended_with = b.method;
              entry.weight = best_weight;
              entry.donors = a.donors;
              for (std::size_t d : b.donors)
                if (std::find(entry.donors.begin(), entry.donors.end(), d) == entry.donors.end())
                  entry.donors.push_back(d);
            }
          }
          for (std::size_t f = job.first; f < job.end; ++f)
            trajectories.at(f, m) = out[f - job.first];
        }
        if (!entry.filled()) {
          for (std::size_t i = 0; i < reasons.size(); ++i) {
            if (i > 0) entry.reason.append("; ");
            entry.reason.append(reasons[i]);
          }
        }
      }
      report.gaps.push_back(std::move(entry));
    }
  }
  return report;
}

}  // namespace kinema::mocap
