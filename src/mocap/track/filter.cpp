#include "kinema/mocap/track/filter.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <numbers>
#include <utility>

#include <Eigen/Dense>

#include "kinema/core/assert.hpp"

namespace kinema::mocap {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Golden-section minimisation of f over [lo, hi] (f unimodal there), to `tolerance` in x.
double golden_minimum(const std::function<double(double)>& f, double lo, double hi,
                      double tolerance) {
  const double inv_phi = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = lo;
  double b = hi;
  double c = b - inv_phi * (b - a);
  double d = a + inv_phi * (b - a);
  double fc = f(c);
  double fd = f(d);
  while (b - a > tolerance) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - inv_phi * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + inv_phi * (b - a);
      fd = f(d);
    }
  }
  return fc < fd ? c : d;
}

// The minimiser of f over a log-spaced grid lo, lo + step … hi, refined by golden section in the
// neighbouring cells (f is evaluated at log10 of the parameter).
double grid_then_golden(const std::function<double(double)>& f, double lo, double hi, double step,
                        double tolerance) {
  double best_x = lo;
  double best_f = std::numeric_limits<double>::infinity();
  for (double x = lo; x <= hi + 1e-12; x += step) {
    const double v = f(x);
    if (v < best_f) {
      best_f = v;
      best_x = x;
    }
  }
  const double a = std::max(lo, best_x - step);
  const double b = std::min(hi, best_x + step);
  const double refined = golden_minimum(f, a, b, tolerance);
  return f(refined) <= best_f ? refined : best_x;
}

// scipy's lfilter (direct form II transposed, a[0] = 1) over `x` from the state `z`, in the
// order of operations of scipy's implementation.
void lfilter_in_place(const IirCoefficients& c, std::vector<double>& x, std::vector<double> z) {
  const std::size_t n = c.b.size();
  for (double& sample : x) {
    const double xn = sample;
    if (n == 1) {
      sample = c.b[0] * xn;
      continue;
    }
    const double yn = z[0] + c.b[0] * xn;
    for (std::size_t i = 0; i + 2 < n; ++i) z[i] = z[i + 1] + xn * c.b[i + 1] - yn * c.a[i + 1];
    z[n - 2] = xn * c.b[n - 1] - yn * c.a[n - 1];
    sample = yn;
  }
}

// scipy's lfilter_zi: the state of the filter after a unit step has settled, from
// (I − Aᵀ) zi = b[1:] − a[1:] b[0] with A the companion matrix of a.
std::vector<double> lfilter_zi(const IirCoefficients& c) {
  const std::size_t n = c.b.size();
  if (n < 2) return {};
  const auto m = static_cast<Eigen::Index>(n - 1);
  Eigen::MatrixXd i_minus_a = Eigen::MatrixXd::Identity(m, m);
  Eigen::VectorXd rhs(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const auto k = static_cast<std::size_t>(i) + 1;
    i_minus_a(i, 0) += c.a[k];
    if (i + 1 < m) i_minus_a(i, i + 1) -= 1.0;
    rhs(i) = c.b[k] - c.a[k] * c.b[0];
  }
  const Eigen::VectorXd zi = i_minus_a.partialPivLu().solve(rhs);
  return {zi.data(), zi.data() + zi.size()};
}

}  // namespace

// ---------------------------------------------------------------------------------------------

core::Result<IirCoefficients> butterworth_lowpass(int order, double cutoff_hz, double rate_hz) {
  if (order < 1 || order > 16)
    return core::invalid_argument(fmt::format("Butterworth order must be 1 to 16, not {}", order));
  if (!(std::isfinite(rate_hz) && rate_hz > 0.0))
    return core::invalid_argument(
        fmt::format("the sample rate must be positive and finite, not {}", rate_hz));
  const double wn = 2.0 * cutoff_hz / rate_hz;
  if (!(std::isfinite(cutoff_hz) && wn > 0.0 && wn < 1.0))
    return core::invalid_argument(
        fmt::format("the cut-off must be between 0 and the Nyquist rate {:g} Hz (exclusive), not "
                    "{:g} Hz",
                    rate_hz / 2.0, cutoff_hz));
  using Complex = std::complex<double>;
  constexpr double kPi = std::numbers::pi;
  // Analog prototype (poles on the unit circle's left half), pre-warped, scaled to the cut-off.
  const double fs = 2.0;
  const double warped = 2.0 * fs * std::tan(kPi * wn / fs);
  std::vector<Complex> poles;
  for (int m = -order + 1; m < order; m += 2)
    poles.push_back(-std::exp(Complex(0.0, kPi * m / (2.0 * order))));
  for (Complex& p : poles) p *= warped;
  double gain = std::pow(warped, order);
  // Bilinear transform: s = 2·fs·(z − 1) / (z + 1); every analog zero at infinity maps to −1.
  const double fs2 = 2.0 * fs;
  Complex denominator(1.0, 0.0);
  for (Complex& p : poles) {
    denominator *= fs2 - p;
    p = (fs2 + p) / (fs2 - p);
  }
  gain *= (Complex(1.0, 0.0) / denominator).real();
  // Multiply out the factors: b = gain · (z + 1)^N, a = Π (z − p).
  std::vector<Complex> a_poly{Complex(1.0, 0.0)};
  std::vector<double> b_poly{1.0};
  for (std::size_t k = 0; k < poles.size(); ++k) {
    std::vector<Complex> next(a_poly.size() + 1, Complex(0.0, 0.0));
    std::vector<double> next_b(b_poly.size() + 1, 0.0);
    for (std::size_t j = 0; j < a_poly.size(); ++j) {
      next[j] += a_poly[j];
      next[j + 1] += a_poly[j] * (-poles[k]);
      next_b[j] += b_poly[j];
      next_b[j + 1] += b_poly[j];
    }
    a_poly = std::move(next);
    b_poly = std::move(next_b);
  }
  IirCoefficients c;
  c.a.reserve(a_poly.size());
  for (const Complex& v : a_poly) c.a.push_back(v.real());
  for (double v : b_poly) c.b.push_back(gain * v);
  return c;
}

std::size_t filtfilt_pad_length(const IirCoefficients& filter) noexcept {
  return 3 * std::max(filter.a.size(), filter.b.size());
}

core::Result<std::vector<double>> filtfilt(const IirCoefficients& filter,
                                           std::span<const double> x) {
  if (filter.a.empty() || filter.b.empty() || filter.a[0] == 0.0)
    return core::invalid_argument("filter coefficients must be non-empty with a[0] != 0");
  IirCoefficients c = filter;
  // Normalise to a[0] = 1 and to equal lengths (scipy pads the shorter with zeros).
  const double a0 = c.a[0];
  for (double& v : c.a) v /= a0;
  for (double& v : c.b) v /= a0;
  const std::size_t taps = std::max(c.a.size(), c.b.size());
  c.a.resize(taps, 0.0);
  c.b.resize(taps, 0.0);
  const std::size_t edge = filtfilt_pad_length(filter);
  if (x.size() <= edge)
    return core::invalid_argument(fmt::format(
        "the signal has {} samples; filtfilt's padding needs more than {}", x.size(), edge));
  const std::size_t n = x.size();
  std::vector<double> ext;
  ext.reserve(n + 2 * edge);
  for (std::size_t i = edge; i >= 1; --i) ext.push_back(2.0 * x[0] - x[i]);
  ext.insert(ext.end(), x.begin(), x.end());
  for (std::size_t i = 0; i < edge; ++i) ext.push_back(2.0 * x[n - 1] - x[n - 2 - i]);
  const std::vector<double> zi = lfilter_zi(c);
  std::vector<double> z(zi.size());
  const double x0 = ext.front();
  for (std::size_t i = 0; i < zi.size(); ++i) z[i] = zi[i] * x0;
  lfilter_in_place(c, ext, z);
  std::reverse(ext.begin(), ext.end());
  const double y0 = ext.front();
  for (std::size_t i = 0; i < zi.size(); ++i) z[i] = zi[i] * y0;
  lfilter_in_place(c, ext, z);
  std::reverse(ext.begin(), ext.end());
  return std::vector<double>(ext.begin() + static_cast<std::ptrdiff_t>(edge),
                             ext.begin() + static_cast<std::ptrdiff_t>(edge + n));
}

// ---------------------------------------------------------------------------------------------

namespace {

// Reinsch's system for abscissae u (unit mean spacing) and weights w: B = R + λ Qᵀ W⁻¹ Q in
// pentadiagonal form, its LDLᵀ factors, the fit and the trace of the hat matrix.
class Reinsch {
 public:
  Reinsch(std::span<const double> u, std::span<const double> y, std::span<const double> w)
      : u_(u), y_(y), w_(w), n_(u.size()), m_(u.size() - 2) {
    h_.resize(n_ - 1);
    for (std::size_t i = 0; i + 1 < n_; ++i) h_[i] = u_[i + 1] - u_[i];
    q0_.resize(m_);
    q1_.resize(m_);
    q2_.resize(m_);
    qty_.resize(m_);
    for (std::size_t k = 0; k < m_; ++k) {
      q0_[k] = 1.0 / h_[k];
      q2_[k] = 1.0 / h_[k + 1];
      q1_[k] = -q0_[k] - q2_[k];
      qty_[k] = (y_[k + 2] - y_[k + 1]) / h_[k + 1] - (y_[k + 1] - y_[k]) / h_[k];
    }
    d_.resize(m_);
    l1_.resize(m_);
    l2_.resize(m_);
    gamma_.resize(m_);
    fit_.resize(n_);
  }

  // Solves for λ: fills the fit; returns (weighted RSS, tr A).
  std::pair<double, double> solve(double lambda) {
    const auto inv_w = [&](std::size_t i) { return w_.empty() ? 1.0 : 1.0 / w_[i]; };
    // Bands of B.
    std::vector<double>& b0 = band0_;
    std::vector<double>& b1 = band1_;
    std::vector<double>& b2 = band2_;
    b0.assign(m_, 0.0);
    b1.assign(m_, 0.0);
    b2.assign(m_, 0.0);
    for (std::size_t k = 0; k < m_; ++k) {
      b0[k] = (h_[k] + h_[k + 1]) / 3.0 +
              lambda * (q0_[k] * q0_[k] * inv_w(k) + q1_[k] * q1_[k] * inv_w(k + 1) +
                        q2_[k] * q2_[k] * inv_w(k + 2));
      if (k + 1 < m_)
        b1[k] = h_[k + 1] / 6.0 +
                lambda * (q1_[k] * q0_[k + 1] * inv_w(k + 1) + q2_[k] * q1_[k + 1] * inv_w(k + 2));
      if (k + 2 < m_) b2[k] = lambda * q2_[k] * q0_[k + 2] * inv_w(k + 2);
    }
    // LDLᵀ with L unit lower, sub-diagonals l1, l2.
    for (std::size_t k = 0; k < m_; ++k) {
      double dk = b0[k];
      if (k >= 1) dk -= l1_[k - 1] * l1_[k - 1] * d_[k - 1];
      if (k >= 2) dk -= l2_[k - 2] * l2_[k - 2] * d_[k - 2];
      d_[k] = dk;
      if (k + 1 < m_) {
        double v = b1[k];
        if (k >= 1) v -= l2_[k - 1] * l1_[k - 1] * d_[k - 1];
        l1_[k] = v / dk;
      } else {
        l1_[k] = 0.0;
      }
      l2_[k] = k + 2 < m_ ? b2[k] / dk : 0.0;
    }
    // Solve B γ = Qᵀ y.
    for (std::size_t k = 0; k < m_; ++k) {
      double z = qty_[k];
      if (k >= 1) z -= l1_[k - 1] * gamma_[k - 1];
      if (k >= 2) z -= l2_[k - 2] * gamma_[k - 2];
      gamma_[k] = z;
    }
    for (std::size_t k = 0; k < m_; ++k) gamma_[k] /= d_[k];
    for (std::size_t kk = m_; kk-- > 0;) {
      if (kk + 1 < m_) gamma_[kk] -= l1_[kk] * gamma_[kk + 1];
      if (kk + 2 < m_) gamma_[kk] -= l2_[kk] * gamma_[kk + 2];
    }
    // f = y − λ W⁻¹ Q γ.
    double rss = 0.0;
    for (std::size_t i = 0; i < n_; ++i) {
      double qg = 0.0;
      if (i < m_) qg += q0_[i] * gamma_[i];
      if (i >= 1 && i - 1 < m_) qg += q1_[i - 1] * gamma_[i - 1];
      if (i >= 2 && i - 2 < m_) qg += q2_[i - 2] * gamma_[i - 2];
      const double r = lambda * inv_w(i) * qg;
      fit_[i] = y_[i] - r;
      rss += (w_.empty() ? 1.0 : w_[i]) * r * r;
    }
    // Central band of S = B⁻¹ (Hutchinson & de Hoog 1985) from Lᵀ S = D⁻¹ L⁻¹, last row first.
    double s_next_diag = 0.0;   // S(i+1, i+1)
    double s_next_off1 = 0.0;   // S(i+1, i+2)
    double s_next2_diag = 0.0;  // S(i+2, i+2)
    double trace_sr = 0.0;
    for (std::size_t i = m_; i-- > 0;) {
      const double s_off2 = -l1_[i] * s_next_off1 - l2_[i] * s_next2_diag;  // S(i, i+2)
      const double s_off1 = -l1_[i] * s_next_diag - l2_[i] * s_next_off1;   // S(i, i+1)
      const double s_diag = 1.0 / d_[i] - l1_[i] * s_off1 - l2_[i] * s_off2;
      trace_sr += s_diag * (h_[i] + h_[i + 1]) / 3.0;
      if (i + 1 < m_) trace_sr += 2.0 * s_off1 * h_[i + 1] / 6.0;
      s_next2_diag = s_next_diag;
      s_next_off1 = s_off1;
      s_next_diag = s_diag;
    }
    return {rss, 2.0 + trace_sr};
  }

  [[nodiscard]] const std::vector<double>& fit() const { return fit_; }
  [[nodiscard]] std::size_t size() const { return n_; }

 private:
  std::span<const double> u_, y_, w_;
  std::size_t n_, m_;
  std::vector<double> h_, q0_, q1_, q2_, qty_, d_, l1_, l2_, gamma_, fit_;
  std::vector<double> band0_, band1_, band2_;
};

}  // namespace

core::Result<SmoothingSpline> smoothing_spline(std::span<const double> x, std::span<const double> y,
                                               std::span<const double> weights,
                                               std::optional<double> lambda) {
  const std::size_t n = x.size();
  if (n < 5)
    return core::invalid_argument(
        fmt::format("a smoothing spline needs at least 5 samples, got {}", n));
  if (y.size() != n || (!weights.empty() && weights.size() != n))
    return core::invalid_argument(fmt::format("x has {} samples but y has {} and the weights {}", n,
                                              y.size(), weights.size()));
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      return core::invalid_argument(fmt::format("sample {} is not finite", i));
    if (i > 0 && !(x[i] > x[i - 1]))
      return core::invalid_argument(
          fmt::format("x must be strictly increasing (x[{}] = {} after {})", i, x[i], x[i - 1]));
    if (!weights.empty() && !(weights[i] > 0.0 && std::isfinite(weights[i])))
      return core::invalid_argument(
          fmt::format("weight {} must be positive, not {}", i, weights[i]));
  }
  if (lambda && !(*lambda >= 0.0 && std::isfinite(*lambda)))
    return core::invalid_argument(
        fmt::format("the smoothing parameter must be non-negative, not {}", *lambda));
  // Abscissae at unit mean spacing keep the banded system well scaled; λ scales by spacing³.
  const double spacing = (x[n - 1] - x[0]) / static_cast<double>(n - 1);
  std::vector<double> u(n);
  for (std::size_t i = 0; i < n; ++i) u[i] = (x[i] - x[0]) / spacing;
  const double scale3 = spacing * spacing * spacing;
  Reinsch system(u, y, weights);
  SmoothingSpline out;
  const double nd = static_cast<double>(n);
  const auto gcv_of = [&](double lam_u) {
    const auto [rss, trace] = system.solve(lam_u);
    const double denominator = nd - trace;
    return nd * rss / (denominator * denominator);
  };
  double lam_u = 0.0;
  if (lambda) {
    lam_u = *lambda / scale3;
    out.gcv = kNaN;
  } else {
    const double log_lam = grid_then_golden(
        [&](double l) {
          const double v = gcv_of(std::pow(10.0, l));
          return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
        },
        -8.0, 14.0, 0.5, 1e-7);
    lam_u = std::pow(10.0, log_lam);
    out.gcv = gcv_of(lam_u);
  }
  const auto [rss, trace] = system.solve(lam_u);
  (void)rss;
  out.values = system.fit();
  out.lambda = lam_u * scale3;
  out.effective_dof = trace;
  return out;
}

// ---------------------------------------------------------------------------------------------

namespace {

struct Filtered {
  std::vector<std::array<double, 2>> mean;       // m_{k|k}
  std::vector<std::array<double, 3>> cov;        // P_{k|k} as (00, 01, 11)
  std::vector<std::array<double, 2>> mean_pred;  // m_{k|k-1}
  std::vector<std::array<double, 3>> cov_pred;   // P_{k|k-1}
  double sum_log_s = 0.0;                        // Σ log S_k over k ≥ 2
  double sum_e2_over_s = 0.0;                    // Σ e_k² / S_k over k ≥ 2
  std::size_t counted = 0;
};

// The forward pass; `keep` false: the likelihood sums only (no per-sample storage).
Filtered kalman_forward(const ConstantVelocityModel& m, std::span<const double> y,
                        bool keep = true) {
  const std::size_t n = y.size();
  Filtered f;
  if (keep) {
    f.mean.resize(n);
    f.cov.resize(n);
    f.mean_pred.resize(n);
    f.cov_pred.resize(n);
  }
  const double dt = m.dt;
  const double q = m.process_noise;
  const double q00 = q * dt * dt * dt / 3.0;
  const double q01 = q * dt * dt / 2.0;
  const double q11 = q * dt;
  std::array<double, 2> x{m.initial_position, m.initial_velocity};
  std::array<double, 3> p{m.initial_position_variance, 0.0, m.initial_velocity_variance};
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0) {
      const std::array<double, 2> xp{x[0] + dt * x[1], x[1]};
      const std::array<double, 3> pp{p[0] + 2.0 * dt * p[1] + dt * dt * p[2] + q00,
                                     p[1] + dt * p[2] + q01, p[2] + q11};
      x = xp;
      p = pp;
    }
    if (keep) {
      f.mean_pred[k] = x;
      f.cov_pred[k] = p;
    }
    const double s = p[0] + m.measurement_noise;
    const double e = y[k] - x[0];
    const double k0 = p[0] / s;
    const double k1 = p[1] / s;
    x = {x[0] + k0 * e, x[1] + k1 * e};
    p = {p[0] - k0 * k0 * s, p[1] - k0 * k1 * s, p[2] - k1 * k1 * s};
    if (k >= 2) {
      f.sum_log_s += std::log(s);
      f.sum_e2_over_s += e * e / s;
      ++f.counted;
    }
    if (keep) {
      f.mean[k] = x;
      f.cov[k] = p;
    }
  }
  return f;
}

double spread_of(std::span<const double> y) {
  double spread = 0.0;
  for (double v : y) spread = std::max(spread, std::abs(v - y[0]));
  return spread;
}

}  // namespace

KalmanSmoothed rts_smooth(const ConstantVelocityModel& model, std::span<const double> y) {
  KINEMA_ASSERT(model.dt > 0.0 && model.measurement_noise > 0.0 && model.process_noise >= 0.0 &&
                    model.initial_position_variance > 0.0 &&
                    model.initial_velocity_variance > 0.0 && !y.empty(),
                "rts_smooth: dt > 0, r > 0, q >= 0, prior variances > 0 and samples required");
  const Filtered f = kalman_forward(model, y);
  const std::size_t n = y.size();
  const double dt = model.dt;
  KalmanSmoothed out;
  out.positions.resize(n);
  out.velocities.resize(n);
  out.process_noise = model.process_noise;
  out.measurement_noise = model.measurement_noise;
  std::array<double, 2> xs = f.mean[n - 1];
  out.positions[n - 1] = xs[0];
  out.velocities[n - 1] = xs[1];
  for (std::size_t k = n - 1; k-- > 0;) {
    // G = P_k Fᵀ (P_{k+1|k})⁻¹.
    const auto& p = f.cov[k];
    const auto& pp = f.cov_pred[k + 1];
    const double pf00 = p[0] + dt * p[1];  // (P Fᵀ)(0,0)
    const double pf01 = p[1];              // (P Fᵀ)(0,1)
    const double pf10 = p[1] + dt * p[2];  // (P Fᵀ)(1,0)
    const double pf11 = p[2];              // (P Fᵀ)(1,1)
    const double det = pp[0] * pp[2] - pp[1] * pp[1];
    if (!(det > 0.0)) {
      // A prediction covariance rounded to singular (noise at its floor): keep the filtered
      // state, which is then as certain as the smoothed one.
      xs = f.mean[k];
      out.positions[k] = xs[0];
      out.velocities[k] = xs[1];
      continue;
    }
    const double i00 = pp[2] / det;
    const double i01 = -pp[1] / det;
    const double i11 = pp[0] / det;
    const double g00 = pf00 * i00 + pf01 * i01;
    const double g01 = pf00 * i01 + pf01 * i11;
    const double g10 = pf10 * i00 + pf11 * i01;
    const double g11 = pf10 * i01 + pf11 * i11;
    const double d0 = xs[0] - f.mean_pred[k + 1][0];
    const double d1 = xs[1] - f.mean_pred[k + 1][1];
    xs = {f.mean[k][0] + g00 * d0 + g01 * d1, f.mean[k][1] + g10 * d0 + g11 * d1};
    out.positions[k] = xs[0];
    out.velocities[k] = xs[1];
  }
  return out;
}

core::Result<void> KalmanOptions::validate() const {
  if (!(std::isfinite(process_noise) && process_noise >= 0.0))
    return core::invalid_argument(
        fmt::format("the process noise must be non-negative, not {}", process_noise));
  if (!(std::isfinite(measurement_noise) && measurement_noise >= 0.0))
    return core::invalid_argument(
        fmt::format("the measurement noise must be non-negative, not {}", measurement_noise));
  return core::ok();
}

ConstantVelocityModel kalman_model_of(std::span<const double> y, double dt, double process_noise,
                                      double measurement_noise) {
  KINEMA_ASSERT(y.size() >= 2 && dt > 0.0, "kalman_model_of: two samples and dt > 0");
  ConstantVelocityModel m;
  m.dt = dt;
  m.process_noise = process_noise;
  m.measurement_noise = measurement_noise;
  const double s = 10.0 * (spread_of(y) + std::sqrt(measurement_noise));
  m.initial_position = y[0];
  m.initial_velocity = (y[1] - y[0]) / dt;
  m.initial_position_variance = s * s;
  m.initial_velocity_variance = s * s / (dt * dt);
  return m;
}

core::Result<KalmanSmoothed> kalman_smooth(std::span<const double> y, double dt,
                                           const KalmanOptions& options) {
  if (auto v = options.validate(); !v) return v.error();
  if (y.size() < 3)
    return core::invalid_argument(
        fmt::format("the Kalman smoother needs at least 3 samples, got {}", y.size()));
  if (!(std::isfinite(dt) && dt > 0.0))
    return core::invalid_argument(fmt::format("dt must be positive, not {}", dt));
  for (std::size_t i = 0; i < y.size(); ++i)
    if (!std::isfinite(y[i]))
      return core::invalid_argument(fmt::format("sample {} is not finite", i));
  double q = options.process_noise;
  double r = options.measurement_noise;
  // The floor of an estimated r: noise-free data (a still or uniformly moving marker) would take
  // it to 0; a billionth of the run's extent keeps the recursions well conditioned.
  const double floor_sd = 1e-9 * std::max(spread_of(y), 1e-3);
  const double kMinVariance = floor_sd * floor_sd;
  if (q == 0.0 || r == 0.0) {
    // The filter run with r = 1 and q = ρ: scaling both noises (and the prior, which
    // kalman_model_of ties to r) by r leaves the innovations and scales their variances by r.
    const double dt3 = dt * dt * dt;
    const auto r_for = [&](double rho, const Filtered& f) {
      if (options.measurement_noise > 0.0) return options.measurement_noise;
      if (options.process_noise > 0.0) return options.process_noise / rho;
      return std::max(kMinVariance, f.sum_e2_over_s / static_cast<double>(f.counted));
    };
    const double spread = spread_of(y);
    const auto run = [&](double rho, double r_prior) {
      // The prior of kalman_model_of in units of r (r_prior standing in for the unknown r).
      ConstantVelocityModel m = kalman_model_of(y, dt, rho, 1.0);
      const double sd = 10.0 * (spread + std::sqrt(r_prior)) / std::sqrt(r_prior);
      m.initial_position_variance = sd * sd;
      m.initial_velocity_variance = sd * sd / (dt * dt);
      return kalman_forward(m, y, false);
    };
    // A first estimate of r from the second differences (an upper bound: they hold motion too).
    double r_guess = 0.0;
    for (std::size_t i = 1; i + 1 < y.size(); ++i) {
      const double d2 = y[i + 1] - 2.0 * y[i] + y[i - 1];
      r_guess += d2 * d2;
    }
    r_guess = std::max(kMinVariance, r_guess / (6.0 * static_cast<double>(y.size() - 2)));
    if (options.measurement_noise > 0.0) r_guess = options.measurement_noise;
    const auto negative_log_likelihood = [&](double log_rho_scaled) {
      const double rho = std::pow(10.0, log_rho_scaled) / dt3;
      const Filtered f = run(rho, r_guess);
      const double rr = r_for(rho, f);
      const double nll = 0.5 * (f.sum_log_s + static_cast<double>(f.counted) * std::log(rr) +
                                f.sum_e2_over_s / rr);
      return std::isfinite(nll) ? nll : std::numeric_limits<double>::infinity();
    };
    const double best = grid_then_golden(negative_log_likelihood, -12.0, 8.0, 0.5, 1e-5);
    const double rho = std::pow(10.0, best) / dt3;
    const Filtered f = run(rho, r_guess);
    r = r_for(rho, f);
    q = rho * r;
  }
  return rts_smooth(kalman_model_of(y, dt, q, r), y);
}

// ---------------------------------------------------------------------------------------------

std::size_t FilterReport::filtered_count() const noexcept {
  return static_cast<std::size_t>(
      std::count_if(runs.begin(), runs.end(), [](const FilteredRun& r) { return r.filtered; }));
}
std::size_t FilterReport::skipped_count() const noexcept { return runs.size() - filtered_count(); }

core::Result<void> LowpassOptions::validate() const {
  if (order < 1 || order > 16)
    return core::invalid_argument(fmt::format("--order must be 1 to 16, not {}", order));
  if (!(std::isfinite(cutoff_hz) && cutoff_hz > 0.0))
    return core::invalid_argument(fmt::format("the cut-off must be positive, not {}", cutoff_hz));
  return core::ok();
}

namespace {

// Runs `filter_signal` over each coordinate of every run of every marker; `minimum` samples a
// run needs (shorter: reported, left as is).
core::Result<FilterReport> filter_runs(
    MarkerTrajectories& t, std::size_t minimum, std::string_view too_short,
    const std::function<core::Result<std::vector<double>>(
        std::span<const double>, std::span<const double>)>& filter_signal) {
  if (auto v = t.validate(); !v) return v.error();
  FilterReport report;
  std::vector<double> times;
  std::vector<double> signal;
  for (std::size_t marker = 0; marker < t.markers.size(); ++marker) {
    for (const FrameRange& run : valid_runs(t, marker)) {
      FilteredRun entry{marker, run, false, {}};
      if (run.size() < minimum) {
        entry.reason = fmt::format("{} samples: {}", run.size(), too_short);
        report.runs.push_back(std::move(entry));
        continue;
      }
      times.assign(t.times.begin() + static_cast<std::ptrdiff_t>(run.first),
                   t.times.begin() + static_cast<std::ptrdiff_t>(run.end));
      std::array<std::vector<double>, 3> out;
      bool failed = false;
      for (int axis = 0; axis < 3 && !failed; ++axis) {
        signal.resize(run.size());
        for (std::size_t f = run.first; f < run.end; ++f)
          signal[f - run.first] = t.at(f, marker)(axis);
        auto filtered = filter_signal(times, signal);
        if (!filtered) {
          entry.reason = filtered.error().message;
          failed = true;
        } else {
          out[static_cast<std::size_t>(axis)] = std::move(*filtered);
        }
      }
      if (!failed) {
        for (std::size_t f = run.first; f < run.end; ++f)
          for (int axis = 0; axis < 3; ++axis)
            t.at(f, marker)(axis) = out[static_cast<std::size_t>(axis)][f - run.first];
        entry.filtered = true;
      }
      report.runs.push_back(std::move(entry));
    }
  }
  return report;
}

}  // namespace

core::Result<FilterReport> lowpass_filter(MarkerTrajectories& trajectories,
                                          const LowpassOptions& options) {
  if (auto v = options.validate(); !v) return v.error();
  if (auto v = trajectories.validate(); !v) return v.error();
  auto coefficients =
      butterworth_lowpass(options.order, options.cutoff_hz, trajectories.frame_rate);
  if (!coefficients) return coefficients.error();
  const std::size_t pad = filtfilt_pad_length(*coefficients);
  return filter_runs(trajectories, pad + 1,
                     fmt::format("not longer than filtfilt's padding of {} samples", pad),
                     [&](std::span<const double>, std::span<const double> x) {
                       return filtfilt(*coefficients, x);
                     });
}

core::Result<FilterReport> gcv_spline_filter(MarkerTrajectories& trajectories) {
  return filter_runs(trajectories, 5, "a smoothing spline needs at least 5",
                     [](std::span<const double> times,
                        std::span<const double> x) -> core::Result<std::vector<double>> {
                       auto s = smoothing_spline(times, x);
                       if (!s) return s.error();
                       return std::move(s->values);
                     });
}

core::Result<FilterReport> kalman_filter(MarkerTrajectories& trajectories,
                                         const KalmanOptions& options) {
  if (auto v = options.validate(); !v) return v.error();
  if (auto v = trajectories.validate(); !v) return v.error();
  const double dt = 1.0 / trajectories.frame_rate;
  return filter_runs(
      trajectories, 3, "the Kalman smoother needs at least 3",
      [&](std::span<const double>, std::span<const double> x) -> core::Result<std::vector<double>> {
        auto s = kalman_smooth(x, dt, options);
        if (!s) return s.error();
        return std::move(s->positions);
      });
}

}  // namespace kinema::mocap
