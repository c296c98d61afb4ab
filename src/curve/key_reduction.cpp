#include "kinema/curve/key_reduction.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "kinema/math/types.hpp"

namespace kinema::curve {
namespace {

using math::Quat;
using math::Vec3;

// Dense samples of one track: every key time plus the frame grid over the key range.
struct Samples {
  std::vector<double> times;
  std::vector<double> values;  // times.size() × width
  std::size_t width = 1;
  [[nodiscard]] std::span<const double> row(std::size_t i) const {
    return {values.data() + i * width, width};
  }
};

Samples sample_track(const Track& track, double rate) {
  Samples s;
  s.width = track.width();
  const double first = track.front_time(), last = track.back_time();
  std::vector<double> times(track.times().begin(), track.times().end());
  const auto frames = static_cast<std::size_t>(std::floor((last - first) * rate + 1e-9));
  for (std::size_t k = 1; k <= frames; ++k) times.push_back(first + static_cast<double>(k) / rate);
  std::sort(times.begin(), times.end());
  const double merge = 1e-9 / rate;
  for (double t : times) {
    if (t > last) continue;
    if (!s.times.empty() && t - s.times.back() <= merge) continue;
    s.times.push_back(t);
  }
  if (s.times.back() != last) s.times.back() = last;
  s.values.resize(s.times.size() * s.width);
  SegmentCursor cursor;
  for (std::size_t i = 0; i < s.times.size(); ++i) {
    track.evaluate(s.times[i], std::span<double>(s.values.data() + i * s.width, s.width), cursor);
  }
  return s;
}

// Solves the symmetric tridiagonal system (diag, off) x = rhs in place (Thomas algorithm; the
// system is positive definite, so no pivoting is needed). rhs has `columns` right-hand sides.
void solve_tridiagonal(std::vector<double> diag, std::vector<double> off, std::vector<double>& rhs,
                       std::size_t columns) {
  const std::size_t n = diag.size();
  for (std::size_t i = 1; i < n; ++i) {
    const double f = off[i - 1] / diag[i - 1];
    diag[i] -= f * off[i - 1];
    for (std::size_t c = 0; c < columns; ++c)
      rhs[i * columns + c] -= f * rhs[(i - 1) * columns + c];
  }
  for (std::size_t i = n; i-- > 0;) {
    for (std::size_t c = 0; c < columns; ++c) {
      double v = rhs[i * columns + c];
      if (i + 1 < n) v -= off[i] * rhs[(i + 1) * columns + c];
      rhs[i * columns + c] = v / diag[i];
    }
  }
}

struct HermiteBasis {
  double h00, h10, h01, h11;
};
HermiteBasis hermite_basis(double u) {
  const double u2 = u * u, u3 = u2 * u;
  return {2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u, -2 * u3 + 3 * u2, u3 - u2};
}

// The C¹ Hermite curve through the samples at `keys` whose tangents best fit every sample
// (least squares), as tangents (keys.size() × width).
std::vector<double> fit_tangents(const Samples& s, const std::vector<std::size_t>& keys) {
  const std::size_t m = keys.size(), w = s.width;
  std::vector<double> diag(m, 0.0), off(m > 0 ? m - 1 : 0, 0.0), rhs(m * w, 0.0);
  for (std::size_t j = 0; j + 1 < m; ++j) {
    const std::size_t a = keys[j], b = keys[j + 1];
    const double dt = s.times[b] - s.times[a];
    for (std::size_t i = a + 1; i < b; ++i) {
      const HermiteBasis h = hermite_basis((s.times[i] - s.times[a]) / dt);
      const double ca = h.h10 * dt, cb = h.h11 * dt;
      diag[j] += ca * ca;
      diag[j + 1] += cb * cb;
      off[j] += ca * cb;
      for (std::size_t c = 0; c < w; ++c) {
        const double r =
            s.values[i * w + c] - h.h00 * s.values[a * w + c] - h.h01 * s.values[b * w + c];
        rhs[j * w + c] += ca * r;
        rhs[(j + 1) * w + c] += cb * r;
      }
    }
  }
  // A light pull towards Catmull-Rom tangents makes the system regular where segments hold no
  // samples between their keys (and costs nothing measurable elsewhere).
  double scale = 0.0;
  for (double d : diag) scale = std::max(scale, d);
  const double lambda = scale > 0.0 ? 1e-9 * scale : 1.0;
  for (std::size_t j = 0; j < m; ++j) {
    const std::size_t lo = keys[j > 0 ? j - 1 : j], hi = keys[j + 1 < m ? j + 1 : j];
    const double dt = s.times[hi] - s.times[lo];
    diag[j] += lambda;
    for (std::size_t c = 0; c < w; ++c) {
      const double cr = dt > 0.0 ? (s.values[hi * w + c] - s.values[lo * w + c]) / dt : 0.0;
      rhs[j * w + c] += lambda * cr;
    }
  }
  solve_tridiagonal(std::move(diag), std::move(off), rhs, w);
  return rhs;
}

// Greedy refinement: starting from the end samples, add the worst sample of every segment whose
// error (as normalised by `error_of`: ≤ 1 is within tolerance) exceeds 1, until none does.
template <class Errors>
std::vector<std::size_t> refine(std::size_t sample_count, Errors errors_for) {
  std::vector<std::size_t> keys{0};
  if (sample_count > 1) keys.push_back(sample_count - 1);
  for (;;) {
    const std::vector<double> errors = errors_for(keys);
    std::vector<std::size_t> added;
    for (std::size_t j = 0; j + 1 < keys.size(); ++j) {
      std::size_t worst = 0;
      double worst_error = 1.0;
      for (std::size_t i = keys[j] + 1; i < keys[j + 1]; ++i) {
        if (errors[i] > worst_error) worst_error = errors[i], worst = i;
      }
      if (worst != 0) added.push_back(worst);
    }
    if (added.empty()) break;
    keys.insert(keys.end(), added.begin(), added.end());
    std::sort(keys.begin(), keys.end());
  }
  // Inserting at every failing segment at once overshoots; one sweep drops each key whose
  // removal keeps every sample within tolerance.
  for (std::size_t j = 1; j + 1 < keys.size();) {
    std::vector<std::size_t> fewer = keys;
    fewer.erase(fewer.begin() + static_cast<std::ptrdiff_t>(j));
    const std::vector<double> errors = errors_for(fewer);
    if (std::all_of(errors.begin(), errors.end(), [](double e) { return e <= 1.0; })) {
      keys = std::move(fewer);
    } else {
      ++j;
    }
  }
  return keys;
}

TrackDesc vector_keys(const Track& track, const Samples& s, const std::vector<std::size_t>& keys,
                      const std::vector<double>& tangents) {
  TrackDesc d;
  d.name = track.name();
  d.type = track.type();
  d.extrapolation = track.extrapolation();
  d.auto_smoothing = track.desc().auto_smoothing;  // no effect on the aligned keys written here
  d.color = track.desc().color;
  if (d.type == TrackType::kColor) {
    // The samples are in the output encoding; the fit is in that space.
    d.color.key_encoding = d.color.output_encoding;
    d.color.interpolate_encoded = d.color.output_encoding == ColorEncoding::kSrgb;
    d.color.clamp_to_gamut = false;
  }
  const std::size_t w = s.width, m = keys.size();
  for (std::size_t j = 0; j < m; ++j) {
    TrackKey k;
    const std::size_t i = keys[j];
    k.time = s.times[i];
    const auto row = s.row(i);
    k.value.assign(row.begin(), row.end());
    k.interpolation = Interpolation::kBezier;
    k.left_type = k.right_type = HandleType::kAligned;
    const double before = j > 0 ? (k.time - s.times[keys[j - 1]]) / 3.0
                                : (m > 1 ? (s.times[keys[1]] - k.time) / 3.0 : 1.0);
    const double after = j + 1 < m ? (s.times[keys[j + 1]] - k.time) / 3.0 : before;
    k.left_handle_time = k.time - before;
    k.right_handle_time = k.time + after;
    k.left_handle_value.resize(w);
    k.right_handle_value.resize(w);
    for (std::size_t c = 0; c < w; ++c) {
      k.left_handle_value[c] = row[c] - tangents[j * w + c] * before;
      k.right_handle_value[c] = row[c] + tangents[j * w + c] * after;
    }
    d.keys.push_back(std::move(k));
  }
  return d;
}

TrackDesc spherical_keys(const Track& track, const Samples& s,
                         const std::vector<std::size_t>& keys) {
  TrackDesc d;
  d.name = track.name();
  d.type = track.type();
  d.extrapolation = track.extrapolation();
  for (std::size_t i : keys) {
    TrackKey k;
    k.time = s.times[i];
    const auto row = s.row(i);
    k.value.assign(row.begin(), row.end());
    k.interpolation = Interpolation::kBezier;
    d.keys.push_back(std::move(k));
  }
  return d;
}

// Per-sample error of `candidate` against the samples, normalised by the tolerances (and the raw
// worst error: units for vectors and translations, radians for rotations and normals).
struct Measured {
  std::vector<double> normalised;
  double worst = 0.0;
};

Measured measure(const Track& candidate, const Samples& s, double tolerance, double angular) {
  Measured out;
  out.normalised.resize(s.times.size());
  std::vector<double> v(s.width);
  SegmentCursor cursor;
  const TrackType type = candidate.type();
  for (std::size_t i = 0; i < s.times.size(); ++i) {
    candidate.evaluate(s.times[i], v, cursor);
    const auto ref = s.row(i);
    double error = 0.0, raw = 0.0;
    if (type == TrackType::kNormal) {
      const Vec3 a(v[0], v[1], v[2]), b(ref[0], ref[1], ref[2]);
      raw = std::atan2(a.cross(b).norm(), a.dot(b));
      error = raw / angular;
    } else if (type == TrackType::kQuaternion || type == TrackType::kTransform) {
      const std::size_t o = type == TrackType::kTransform ? 3 : 0;
      const Quat a(v[o], v[o + 1], v[o + 2], v[o + 3]),
          b(ref[o], ref[o + 1], ref[o + 2], ref[o + 3]);
      raw = a.angularDistance(b);
      error = raw / angular;
      if (o == 3) {
        const double d = (Vec3(v[0], v[1], v[2]) - Vec3(ref[0], ref[1], ref[2])).norm();
        error = std::max(error, d / tolerance);
        raw = std::max(raw, d);
      }
    } else {
      double sum = 0.0;
      for (std::size_t c = 0; c < s.width; ++c) sum += (v[c] - ref[c]) * (v[c] - ref[c]);
      raw = std::sqrt(sum);
      error = raw / tolerance;
    }
    out.normalised[i] = error;
    out.worst = std::max(out.worst, raw);
  }
  return out;
}

}  // namespace

double ReduceResult::ratio() const noexcept {
  std::size_t before = 0, after = 0;
  for (const TrackReduction& t : tracks) before += t.keys_before, after += t.keys_after;
  return after > 0 ? static_cast<double>(before) / static_cast<double>(after) : 1.0;
}

core::Result<ReduceResult> reduce_keys(const Clip& clip, const ReduceOptions& options) {
  if (!std::isfinite(options.tolerance) || !(options.tolerance > 0.0)) {
    return core::invalid_argument(
        fmt::format("tolerance {} must be a positive number", options.tolerance));
  }
  const double angular =
      options.angular_tolerance > 0.0 ? options.angular_tolerance : options.tolerance;
  if (!std::isfinite(angular)) {
    return core::invalid_argument("the angular tolerance must be finite");
  }
  const double rate = options.sample_rate > 0.0 ? options.sample_rate : clip.frame_rate();
  if (!std::isfinite(rate)) return core::invalid_argument("the sample rate must be finite");

  ClipDesc out;
  out.name = clip.name();
  out.duration = clip.duration();
  out.frame_rate = clip.frame_rate();
  std::vector<TrackReduction> reports;
  for (const Track& track : clip.tracks()) {
    const Samples s = sample_track(track, rate);
    const bool spherical = track.type() == TrackType::kNormal ||
                           track.type() == TrackType::kQuaternion ||
                           track.type() == TrackType::kTransform;
    const auto build_candidate = [&](const std::vector<std::size_t>& keys) {
      TrackDesc d = spherical ? spherical_keys(track, s, keys)
                              : vector_keys(track, s, keys, fit_tangents(s, keys));
      return Track::build(std::move(d));
    };
    bool failed = false;
    core::Error failure;
    const std::vector<std::size_t> keys =
        refine(s.times.size(), [&](const std::vector<std::size_t>& k) {
          auto candidate = build_candidate(k);
          if (!candidate) {
            // Cannot happen for data sampled from a valid track; keep every sample rather than lose
            // it.
            failed = true;
            failure = candidate.error();
            return std::vector<double>(s.times.size(), 0.0);
          }
          return measure(*candidate, s, options.tolerance, angular).normalised;
        });
    if (failed) return failure;
    auto reduced = build_candidate(keys);
    if (!reduced) return reduced.error();
    if (keys.size() >= track.times().size()) {
      // Already as sparse as it gets (e.g. easing keys, which Bézier keys only approximate):
      // keep the original, which is exact.
      reports.push_back(
          {track.name(), track.times().size(), track.times().size(), s.times.size(), 0.0});
      out.tracks.push_back(track.desc());
      continue;
    }
    const Measured final_error = measure(*reduced, s, options.tolerance, angular);
    reports.push_back(
        {track.name(), track.times().size(), keys.size(), s.times.size(), final_error.worst});
    out.tracks.push_back(reduced->desc());
  }
  auto reduced_clip = Clip::build(std::move(out));
  if (!reduced_clip) return reduced_clip.error();
  return ReduceResult{std::move(*reduced_clip), std::move(reports)};
}

}  // namespace kinema::curve
