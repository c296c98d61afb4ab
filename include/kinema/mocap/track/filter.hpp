#pragma once
/// @file
/// Filtering of marker trajectories, run by run (a filter never bridges a gap: each contiguous run
/// of a marker is filtered apart, each coordinate apart): a zero-lag Butterworth low-pass equal to
/// scipy's `filtfilt(*butter(N, fc, fs=rate), x)`, a smoothing spline whose smoothing is chosen by
/// generalised cross-validation (Craven & Wahba 1979), and a constant-velocity Kalman smoother
/// (Rauch, Tung & Striebel 1965) whose noise comes from the data by maximum likelihood.
///
/// Units: positions in metres, times in seconds, rates and cut-offs in hertz. These are batch
/// routines over whole runs: they allocate per run (not hot paths).
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/mocap/track/runs.hpp"

namespace kinema::mocap {

// ---------------------------------------------------------------------------------------------
// Butterworth low-pass, zero lag.

/// A digital IIR filter's transfer function b(z) / a(z), coefficients of z⁰, z⁻¹ …, a[0] = 1.
struct IirCoefficients {
  std::vector<double> b{};
  std::vector<double> a{};
};

/// The digital Butterworth low-pass of order `order` and cut-off `cutoff_hz` at sample rate
/// `rate_hz`, as `scipy.signal.butter(order, cutoff_hz, fs=rate_hz)` designs it: the analog
/// prototype's poles, pre-warped (2·fs·tan(π·Wn / fs) with fs = 2, Wn = 2·fc / rate) and mapped by
/// the bilinear transform, multiplied out into b and a. Fails with kInvalidArgument when the order
/// is not in [1, 16] or the cut-off is not strictly between 0 and the Nyquist rate (rate / 2).
[[nodiscard]] core::Result<IirCoefficients> butterworth_lowpass(int order, double cutoff_hz,
                                                                double rate_hz);

/// scipy filtfilt's default padding: 3 · max(len(a), len(b)) samples at each end (odd
/// extension). A signal needs more samples than this to be filtered.
[[nodiscard]] std::size_t filtfilt_pad_length(const IirCoefficients& filter) noexcept;

/// Forward-backward filtering of `x`, equal to `scipy.signal.filtfilt(b, a, x)` with its defaults
/// (padtype "odd", padlen 3·max(len(a), len(b)), method "pad"): `x` extended at each end by its
/// odd reflection about the end sample, filtered forwards from the steady state of a step of the
/// first sample (scipy's lfilter_zi), backwards likewise, the padding cut off. Fails with
/// kInvalidArgument when x.size() ≤ filtfilt_pad_length(filter) (scipy raises there too), when
/// the coefficients are empty or a[0] = 0. Cost: O(len(x) · len(a)).
[[nodiscard]] core::Result<std::vector<double>> filtfilt(const IirCoefficients& filter,
                                                         std::span<const double> x);

// ---------------------------------------------------------------------------------------------
// Smoothing spline with generalised cross-validation.

/// A cubic smoothing spline's values at its abscissae.
struct SmoothingSpline {
  std::vector<double> values{};  ///< f(x_i), one per sample.
  double lambda = 0.0;           ///< The smoothing parameter used (y-unit² per x-unit³ scale).
  /// The GCV score n · RSS_w / (n − tr A)² at lambda (NaN when lambda was given).
  double gcv = 0.0;
  double effective_dof = 0.0;  ///< tr A(λ): from 2 (a straight line) to n (interpolation).
};

/// The natural cubic spline f minimising Σ wᵢ (yᵢ − f(xᵢ))² + λ ∫ f''(x)² dx — Reinsch's
/// algorithm (Reinsch 1967; Green & Silverman 1994, ch. 2): the second derivatives γ at the
/// interior knots solve the pentadiagonal (R + λ Qᵀ W⁻¹ Q) γ = Qᵀ y (banded LDLᵀ), then
/// f = y − λ W⁻¹ Q γ. With `lambda` nullopt λ minimises the generalised cross-validation score
/// V(λ) = n · Σ wᵢ (yᵢ − fᵢ)² / (n − tr A(λ))² (Craven & Wahba 1979), tr A from the central band
/// of the inverse (Hutchinson & de Hoog 1985), searched over log λ (a grid of 10^(1/2) steps over
/// 10⁻⁸ … 10¹⁴ · spacing³, then golden-section refinement). The objective is scipy's
/// `make_smoothing_spline(x, y, w, lam)`. `weights` empty means all 1. Written from the
/// mathematics (Woltring's GCVSPL, whose licence forbids commercial use, is not its source).
/// Fails with kInvalidArgument when fewer than 5 samples, sizes differ, x is not strictly
/// increasing, a value is not finite, a weight is not positive, or lambda < 0. Cost: O(n) per λ.
[[nodiscard]] core::Result<SmoothingSpline> smoothing_spline(
    std::span<const double> x, std::span<const double> y, std::span<const double> weights = {},
    std::optional<double> lambda = std::nullopt);

// ---------------------------------------------------------------------------------------------
// Constant-velocity Kalman smoother.

/// The linear-Gaussian constant-velocity model of one coordinate: state (position, velocity),
/// x_{k+1} = F x_k + w_k with F = [1 dt; 0 1] and w_k ~ N(0, q·[dt³/3 dt²/2; dt²/2 dt]) (white
/// acceleration of spectral density q), measurement y_k = position + v_k, v_k ~ N(0, r), prior
/// x_0 ~ N(initial_state, initial_covariance).
struct ConstantVelocityModel {
  double dt = 0.0;                 ///< Seconds between samples (> 0).
  double process_noise = 0.0;      ///< q, unit² / s³ (≥ 0).
  double measurement_noise = 0.0;  ///< r, unit² (> 0).
  double initial_position = 0.0;   ///< Prior mean of the first position.
  double initial_velocity = 0.0;   ///< Prior mean of the first velocity (unit / s).
  double initial_position_variance = 1.0;
  double initial_velocity_variance = 1.0;
};

/// Smoothed states of a Kalman smoother.
struct KalmanSmoothed {
  std::vector<double> positions{};   ///< E[position_k | all y], one per sample.
  std::vector<double> velocities{};  ///< E[velocity_k | all y] (unit / s).
  double process_noise = 0.0;        ///< q used (unit² / s³).
  double measurement_noise = 0.0;    ///< r used (unit²).
};

/// The Rauch–Tung–Striebel smoother of `model` over `y` (Rauch, Tung & Striebel 1965): a Kalman
/// filter forwards, the RTS recursion backwards; the result is the posterior mean of the states,
/// i.e. the minimiser of the model's quadratic negative log-posterior. Precondition
/// (KINEMA_ASSERT): dt > 0, r > 0, q ≥ 0, prior variances > 0, y not empty. Cost: O(n).
[[nodiscard]] KalmanSmoothed rts_smooth(const ConstantVelocityModel& model,
                                        std::span<const double> y);

/// Noise of the Kalman smoother; a value of 0 is estimated from the data.
struct KalmanOptions {
  /// q, the white-acceleration spectral density (m² / s³); 0: maximum likelihood.
  double process_noise = 0.0;
  /// r, the measurement variance (m²); 0: maximum likelihood.
  double measurement_noise = 0.0;
  /// kInvalidArgument, saying which, for a negative or non-finite noise.
  [[nodiscard]] core::Result<void> validate() const;
};

/// The constant-velocity smoother of samples `y` taken `dt` seconds apart: rts_smooth with the
/// noise of `options`, an unknown one chosen to maximise the likelihood of the innovations of
/// samples 2 … n−1 (both unknown: the likelihood is maximised over q / r, r in closed form, by a
/// log grid and golden-section refinement), and the weak prior x_0 ~ N((y_0, (y_1 − y_0) / dt),
/// diag(s², (s / dt)²)) with s = 10 · (max |y − y_0| + √r). An estimated r is at least
/// (10⁻⁹ · max(max |y − y_0|, 1 mm))², so that noise-free samples (a still marker) keep the
/// recursions well conditioned. Fails with kInvalidArgument for fewer than 3 samples, a
/// non-finite sample, dt ≤ 0 or bad options.
[[nodiscard]] core::Result<KalmanSmoothed> kalman_smooth(std::span<const double> y, double dt,
                                                         const KalmanOptions& options = {});

/// The prior kalman_smooth puts on the first state (see there), for a model with the given noise.
[[nodiscard]] ConstantVelocityModel kalman_model_of(std::span<const double> y, double dt,
                                                    double process_noise, double measurement_noise);

// ---------------------------------------------------------------------------------------------
// Filtering trajectories.

/// What happened to one run of one marker.
struct FilteredRun {
  std::size_t marker = 0;
  FrameRange frames{};
  bool filtered = false;
  std::string reason{};  ///< Why it was left as it is (empty when filtered).
};

/// The runs a trajectory filter visited, marker by marker in frame order.
struct FilterReport {
  std::vector<FilteredRun> runs{};
  [[nodiscard]] std::size_t filtered_count() const noexcept;
  [[nodiscard]] std::size_t skipped_count() const noexcept;
};

/// The zero-lag Butterworth low-pass of kinema mocap filter --lowpass.
struct LowpassOptions {
  double cutoff_hz = 6.0;  ///< Cut-off (Hz), below the Nyquist rate.
  int order = 2;  ///< scipy's `butter` order N (filtfilt runs it twice: 2N in effect), 1–16.
  [[nodiscard]] core::Result<void> validate() const;
};

/// Low-passes every run of every marker with filtfilt(butterworth_lowpass(order, cutoff,
/// frame_rate)), each coordinate apart; a run not longer than the padding is left as it is and
/// reported. Gaps stay gaps. Fails with kInvalidArgument when the trajectories or options are
/// invalid, or the cut-off is not below the Nyquist rate of the frame rate.
[[nodiscard]] core::Result<FilterReport> lowpass_filter(MarkerTrajectories& trajectories,
                                                        const LowpassOptions& options = {});

/// The GCV smoothing spline over every run (≥ 5 samples; shorter runs are reported and kept),
/// each coordinate with its own λ, abscissae the frame times. Fails with kInvalidArgument when
/// the trajectories are invalid.
[[nodiscard]] core::Result<FilterReport> gcv_spline_filter(MarkerTrajectories& trajectories);

/// The constant-velocity Kalman smoother over every run (≥ 3 samples), each coordinate apart,
/// noise from `options` or from each run's data. Fails with kInvalidArgument when the
/// trajectories or options are invalid.
[[nodiscard]] core::Result<FilterReport> kalman_filter(MarkerTrajectories& trajectories,
                                                       const KalmanOptions& options = {});

}  // namespace kinema::mocap
