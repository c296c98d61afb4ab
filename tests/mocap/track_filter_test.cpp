// Filters of marker trajectories against closed forms and naive references: the Butterworth
// response at DC and at the cut-off, the smoothing spline's limits (interpolation at λ = 0, the
// least-squares line as λ → ∞, lines kept for any λ), GCV on known noise, the RTS smoother
// against a dense least-squares solve of the same model, and the run-by-run behaviour.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "kinema/mocap/track/filter.hpp"

namespace kinema::mocap {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::complex<double> response(const IirCoefficients& c, double frequency_hz, double rate_hz) {
  const std::complex<double> z_inv =
      std::polar(1.0, -2.0 * std::numbers::pi * frequency_hz / rate_hz);
  std::complex<double> num = 0.0;
  std::complex<double> den = 0.0;
  std::complex<double> power = 1.0;
  for (std::size_t i = 0; i < c.b.size(); ++i) {
    num += c.b[i] * power;
    den += c.a[i] * power;
    power *= z_inv;
  }
  return num / den;
}

TEST(Butterworth, UnitGainAtDcAndHalfPowerAtTheCutoff) {
  for (int order : {1, 2, 3, 4, 6}) {
    for (const auto& [fc, rate] :
         {std::pair{6.0, 60.0}, std::pair{10.0, 100.0}, std::pair{40.0, 120.0}}) {
      const auto c = butterworth_lowpass(order, fc, rate);
      ASSERT_TRUE(c);
      EXPECT_EQ(c->b.size(), static_cast<std::size_t>(order + 1));
      EXPECT_DOUBLE_EQ(c->a[0], 1.0);
      EXPECT_NEAR(std::abs(response(*c, 0.0, rate)), 1.0, 1e-12);
      EXPECT_NEAR(std::abs(response(*c, fc, rate)), 1.0 / std::sqrt(2.0), 1e-12) << order;
      // Maximally flat: the gain falls monotonically (checked at a few frequencies).
      EXPECT_GT(std::abs(response(*c, fc / 2, rate)), std::abs(response(*c, fc, rate)));
      EXPECT_LT(std::abs(response(*c, std::min(rate / 2 * 0.99, fc * 1.5), rate)),
                1.0 / std::sqrt(2.0));
    }
  }
}

TEST(Butterworth, RefusesBadDesigns) {
  EXPECT_FALSE(butterworth_lowpass(0, 6.0, 60.0));
  EXPECT_FALSE(butterworth_lowpass(17, 6.0, 60.0));
  EXPECT_FALSE(butterworth_lowpass(2, 30.0, 60.0));  // at Nyquist
  EXPECT_FALSE(butterworth_lowpass(2, 0.0, 60.0));
  EXPECT_FALSE(butterworth_lowpass(2, 6.0, 0.0));
  const auto e = butterworth_lowpass(2, 40.0, 60.0);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("Nyquist rate 30 Hz"), std::string::npos) << e.error().message;
}

TEST(Filtfilt, KeepsAConstantAndRefusesShortSignals) {
  const auto c = butterworth_lowpass(2, 6.0, 60.0);
  ASSERT_TRUE(c);
  EXPECT_EQ(filtfilt_pad_length(*c), 9U);
  const std::vector<double> constant(10, 1.234);
  const auto y = filtfilt(*c, constant);
  ASSERT_TRUE(y);
  for (double v : *y) EXPECT_NEAR(v, 1.234, 1e-12);
  const auto short_one = filtfilt(*c, std::vector<double>(9, 1.0));
  ASSERT_FALSE(short_one);
  EXPECT_NE(short_one.error().message.find("needs more than 9"), std::string::npos);
}

TEST(Filtfilt, ZeroPhaseAndTheSquaredGainOnASinusoid) {
  // Far from the ends, filtfilt scales a sinusoid by |H|² and does not shift it.
  const double rate = 100.0;
  const auto c = butterworth_lowpass(2, 8.0, rate);
  ASSERT_TRUE(c);
  const double f = 5.0;
  std::vector<double> x(2000);
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = std::sin(2.0 * std::numbers::pi * f * static_cast<double>(i) / rate);
  const auto y = filtfilt(*c, x);
  ASSERT_TRUE(y);
  const double gain2 = std::norm(response(*c, f, rate));
  for (std::size_t i = 500; i < 1500; ++i) EXPECT_NEAR((*y)[i], gain2 * x[i], 1e-9);
}

TEST(SmoothingSpline, InterpolatesAtZeroAndFitsTheLeastSquaresLineAtInfinity) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::vector<double> x;
  std::vector<double> y;
  double t = 0.0;
  for (int i = 0; i < 30; ++i) {
    t += 0.5 + 0.05 * (i % 3);
    x.push_back(t);
    y.push_back(std::sin(t) + noise(rng));
  }
  const auto interp = smoothing_spline(x, y, {}, 0.0);
  ASSERT_TRUE(interp);
  for (std::size_t i = 0; i < y.size(); ++i) EXPECT_NEAR(interp->values[i], y[i], 1e-12);
  EXPECT_NEAR(interp->effective_dof, 30.0, 1e-9);
  // λ → ∞: the ordinary least-squares line.
  const auto line = smoothing_spline(x, y, {}, 1e12);
  ASSERT_TRUE(line);
  Eigen::MatrixXd a(30, 2);
  Eigen::VectorXd b(30);
  for (int i = 0; i < 30; ++i) {
    a(i, 0) = 1.0;
    a(i, 1) = x[static_cast<std::size_t>(i)];
    b(i) = y[static_cast<std::size_t>(i)];
  }
  const Eigen::Vector2d coef = a.colPivHouseholderQr().solve(b);
  for (std::size_t i = 0; i < x.size(); ++i)
    EXPECT_NEAR(line->values[i], coef(0) + coef(1) * x[i], 1e-6);
  EXPECT_NEAR(line->effective_dof, 2.0, 1e-4);
  // A straight line is kept whatever λ (it is in the penalty's null space).
  std::vector<double> straight;
  for (double v : x) straight.push_back(3.0 - 0.25 * v);
  for (double lam : {0.0, 0.1, 10.0, 1e6}) {
    const auto s = smoothing_spline(x, straight, {}, lam);
    ASSERT_TRUE(s);
    for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(s->values[i], straight[i], 1e-9);
  }
}

TEST(SmoothingSpline, GcvOnKnownNoiseRecoversTheSignal) {
  // 60 Hz samples of a 1 Hz motion with 1 mm noise: GCV's residual is near the noise, and the
  // fit is closer to the truth than the samples are.
  std::mt19937 rng(11);
  const double sigma = 0.001;
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<double> t;
  std::vector<double> truth;
  std::vector<double> y;
  for (int i = 0; i < 300; ++i) {
    t.push_back(i / 60.0);
    truth.push_back(0.1 * std::sin(2.0 * std::numbers::pi * t.back()) + 0.02 * t.back());
    y.push_back(truth.back() + noise(rng));
  }
  const auto s = smoothing_spline(t, y);
  ASSERT_TRUE(s);
  double residual = 0.0;
  double error = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    residual += (y[i] - s->values[i]) * (y[i] - s->values[i]);
    error += (truth[i] - s->values[i]) * (truth[i] - s->values[i]);
  }
  residual = std::sqrt(residual / 300.0);
  error = std::sqrt(error / 300.0);
  EXPECT_GT(residual, 0.8 * sigma);
  EXPECT_LT(residual, 1.05 * sigma);
  EXPECT_LT(error, 0.4 * sigma);
  EXPECT_GT(s->effective_dof, 3.0);
  EXPECT_LT(s->effective_dof, 80.0);
  EXPECT_TRUE(std::isfinite(s->gcv));
}

TEST(SmoothingSpline, RefusesBadInput) {
  const std::vector<double> x{0, 1, 2, 3, 4};
  const std::vector<double> y{0, 1, 0, 1, 0};
  EXPECT_FALSE(smoothing_spline(std::vector<double>{0, 1, 2, 3}, std::vector<double>{0, 1, 2, 3}));
  EXPECT_FALSE(smoothing_spline(std::vector<double>{0, 1, 1, 3, 4}, y));
  EXPECT_FALSE(smoothing_spline(x, std::vector<double>{0, 1, kNaN, 1, 0}));
  EXPECT_FALSE(smoothing_spline(x, y, std::vector<double>{1, 1, 0, 1, 1}));
  EXPECT_FALSE(smoothing_spline(x, y, {}, -1.0));
}

// The smoother's posterior mean, by a dense solve of the normal equations of
// Σ (y − p)² / r + Σ wᵀ Q⁻¹ w + (x₀ − m₀)ᵀ P₀⁻¹ (x₀ − m₀).
std::vector<double> dense_smooth(const ConstantVelocityModel& m, const std::vector<double>& y) {
  const auto n = static_cast<Eigen::Index>(y.size());
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(2 * n);
  Eigen::Matrix2d q;
  const double dt = m.dt;
  q << dt * dt * dt / 3, dt * dt / 2, dt * dt / 2, dt;
  q *= m.process_noise;
  const Eigen::Matrix2d qi = q.inverse();
  Eigen::Matrix2d f;
  f << 1, dt, 0, 1;
  // Prior.
  h(0, 0) += 1.0 / m.initial_position_variance;
  h(1, 1) += 1.0 / m.initial_velocity_variance;
  g(0) += m.initial_position / m.initial_position_variance;
  g(1) += m.initial_velocity / m.initial_velocity_variance;
  for (Eigen::Index k = 0; k < n; ++k) {
    h(2 * k, 2 * k) += 1.0 / m.measurement_noise;
    g(2 * k) += y[static_cast<std::size_t>(k)] / m.measurement_noise;
    if (k + 1 < n) {
      // w = x_{k+1} − F x_k = [−F I] [x_k; x_{k+1}].
      Eigen::Matrix<double, 2, 4> j;
      j << -f, Eigen::Matrix2d::Identity();
      h.block<4, 4>(2 * k, 2 * k) += j.transpose() * qi * j;
    }
  }
  const Eigen::VectorXd x = h.ldlt().solve(g);
  std::vector<double> p(y.size());
  for (Eigen::Index k = 0; k < n; ++k) p[static_cast<std::size_t>(k)] = x(2 * k);
  return p;
}

TEST(KalmanSmoother, RtsEqualsTheDenseLeastSquaresSolution) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<double> y;
  for (int i = 0; i < 80; ++i) y.push_back(0.5 * std::sin(i / 10.0) + noise(rng));
  for (const auto& [q, r] : {std::pair{1.0, 4e-6}, std::pair{50.0, 1e-6}, std::pair{0.01, 1e-4}}) {
    const ConstantVelocityModel m = kalman_model_of(y, 1.0 / 60.0, q, r);
    const KalmanSmoothed s = rts_smooth(m, y);
    const std::vector<double> expected = dense_smooth(m, y);
    for (std::size_t i = 0; i < y.size(); ++i) EXPECT_NEAR(s.positions[i], expected[i], 1e-9) << q;
  }
}

TEST(KalmanSmoother, NoiseFromTheDataIsNearTheTruth) {
  // A constant-velocity model's own output: the maximum-likelihood noise is near the true one.
  std::mt19937 rng(5);
  const double dt = 1.0 / 60.0;
  const double q = 2.0;
  const double r = 1e-6;
  std::normal_distribution<double> unit(0.0, 1.0);
  Eigen::Matrix2d cov;
  cov << dt * dt * dt / 3, dt * dt / 2, dt * dt / 2, dt;
  const Eigen::Matrix2d l = (q * cov).llt().matrixL();
  Eigen::Vector2d x(0.3, 0.5);
  std::vector<double> y;
  std::vector<double> truth;
  for (int i = 0; i < 3000; ++i) {
    truth.push_back(x(0));
    y.push_back(x(0) + std::sqrt(r) * unit(rng));
    x = Eigen::Vector2d(x(0) + dt * x(1), x(1)) + l * Eigen::Vector2d(unit(rng), unit(rng));
  }
  const auto s = kalman_smooth(y, dt);
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->measurement_noise / r, 1.0, 0.15);
  EXPECT_NEAR(std::log(s->process_noise / q), 0.0, 0.3);
  double raw = 0.0;
  double smoothed = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    raw += (y[i] - truth[i]) * (y[i] - truth[i]);
    smoothed += (s->positions[i] - truth[i]) * (s->positions[i] - truth[i]);
  }
  EXPECT_LT(smoothed, 0.7 * raw);
  // Given noise is used as given.
  const auto given = kalman_smooth(y, dt, {.process_noise = 3.0, .measurement_noise = 2e-6});
  ASSERT_TRUE(given);
  EXPECT_DOUBLE_EQ(given->process_noise, 3.0);
  EXPECT_DOUBLE_EQ(given->measurement_noise, 2e-6);
  EXPECT_FALSE(kalman_smooth(std::vector<double>{1.0, 2.0}, dt));
  EXPECT_FALSE(kalman_smooth(y, dt, {.process_noise = -1.0}));
}

MarkerTrajectories gapped_take() {
  // Marker A seen at frames 0–29 and 33–99, B at 0–99 and C at 0–7 only (too short).
  MarkerTrajectories t = make_trajectories({"A", "B", "C"}, 100, 60.0);
  for (std::size_t f = 0; f < 100; ++f) {
    const double s = static_cast<double>(f) / 60.0;
    const math::Vec3 p(std::sin(3 * s), std::cos(2 * s), 0.01 * static_cast<double>(f % 2));
    if (f < 30 || f >= 33) t.at(f, 0) = p;
    t.at(f, 1) = p + math::Vec3(1, 0, 0);
    if (f < 8) t.at(f, 2) = p;
  }
  return t;
}

TEST(TrajectoryFilters, EachRunApartGapsKeptShortRunsReported) {
  MarkerTrajectories t = gapped_take();
  const MarkerTrajectories before = t;
  const auto report = lowpass_filter(t, {.cutoff_hz = 6.0, .order = 2});
  ASSERT_TRUE(report) << report.error().message;
  ASSERT_EQ(report->runs.size(), 4U);
  EXPECT_EQ(report->filtered_count(), 3U);
  EXPECT_EQ(report->skipped_count(), 1U);
  EXPECT_EQ(report->runs[3].marker, 2U);
  EXPECT_NE(report->runs[3].reason.find("padding of 9"), std::string::npos);
  for (std::size_t f = 30; f < 33; ++f) EXPECT_TRUE(std::isnan(t.at(f, 0).x()));
  for (std::size_t f = 0; f < 8; ++f) EXPECT_EQ(t.at(f, 2), before.at(f, 2));
  // The second run of A equals filtfilt of that run alone (nothing leaks across the gap).
  const auto c = butterworth_lowpass(2, 6.0, 60.0);
  ASSERT_TRUE(c);
  std::vector<double> run;
  for (std::size_t f = 33; f < 100; ++f) run.push_back(before.at(f, 0).y());
  const auto expected = filtfilt(*c, run);
  ASSERT_TRUE(expected);
  for (std::size_t f = 33; f < 100; ++f) EXPECT_DOUBLE_EQ(t.at(f, 0).y(), (*expected)[f - 33]);
  // The 30 Hz alternation of z is removed.
  EXPECT_LT(std::abs(t.at(50, 1).z() - 0.005), 1e-3);

  MarkerTrajectories g = gapped_take();
  const auto gcv = gcv_spline_filter(g);
  ASSERT_TRUE(gcv);
  EXPECT_EQ(gcv->filtered_count(), 4U);
  EXPECT_LT(std::abs(g.at(50, 1).z() - 0.005), 2e-3);
  MarkerTrajectories k = gapped_take();
  const auto kalman = kalman_filter(k);
  ASSERT_TRUE(kalman);
  EXPECT_EQ(kalman->filtered_count(), 4U);
  EXPECT_TRUE(std::isnan(k.at(31, 0).x()));

  // A marker standing still, and one moving in a straight line at constant speed, come out as
  // they went in (no noise to find: the estimates hit their floors without failing).
  MarkerTrajectories still = make_trajectories({"S", "L"}, 50, 60.0);
  for (std::size_t f = 0; f < 50; ++f) {
    still.at(f, 0) = math::Vec3(0.1, 0.2, 0.3);
    still.at(f, 1) = math::Vec3(0.01 * static_cast<double>(f), 1.0, -0.02 * static_cast<double>(f));
  }
  for (int which = 0; which < 3; ++which) {
    MarkerTrajectories u = still;
    const auto r = which == 0   ? lowpass_filter(u)
                   : which == 1 ? gcv_spline_filter(u)
                                : kalman_filter(u);
    ASSERT_TRUE(r) << which;
    EXPECT_EQ(r->filtered_count(), 2U);
    for (std::size_t i = 0; i < u.positions.size(); ++i) {
      // filtfilt keeps a line only away from its padded ends (its start-up assumes a step).
      if (which == 0 && i % 2 == 1) continue;
      EXPECT_LT((u.positions[i] - still.positions[i]).norm(), 1e-9) << which << " " << i;
    }
  }

  MarkerTrajectories bad = gapped_take();
  EXPECT_FALSE(lowpass_filter(bad, {.cutoff_hz = 30.0}));
  EXPECT_FALSE(lowpass_filter(bad, {.order = 0}));
}

}  // namespace
}  // namespace kinema::mocap
