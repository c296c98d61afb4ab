#pragma once
/// @file
/// Gap filling of marker trajectories: a gap (frames where a marker is not seen, between two runs
/// where it is) is bridged from the marker's own samples either side (linear, spline), from
/// the shape of another marker (pattern), from markers of the same segment (rigid body) or from the
/// correlations between all markers (PCA, Gløersen & Federolf 2016); `auto` picks per gap. Every
/// method reads only samples that were seen (never another fill), so the result does not depend on
/// the order of the gaps; none extrapolates past the ends of a marker's data unless asked.
///
/// Units: metres and seconds (times of the trajectories). Batch routines: they allocate.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/mocap/track/runs.hpp"

namespace kinema::mocap {

/// How a gap is filled.
enum class FillMethod {
  kAuto,     ///< Per gap, by its length and the donors at hand (see FillOptions).
  kLinear,   ///< Straight line between the samples either side.
  kSpline,   ///< Interpolating cubic (or quintic) spline through the samples either side.
  kPattern,  ///< The donor marker's path, offset by a linear blend of the offsets at the ends.
  kRigid,    ///< Markers of the same segment: a least-squares rigid motion per frame.
  kPca,      ///< Principal components of all markers seen through the gap (Gløersen & Federolf).
  kNone,     ///< (Reported only) left unfilled.
};

/// "auto", "linear", "spline", "pattern", "rigid", "pca" (and "none").
[[nodiscard]] std::string_view to_string(FillMethod method) noexcept;
/// The method of a name of to_string (not "none"). Fails with kInvalidArgument naming the choices.
[[nodiscard]] core::Result<FillMethod> parse_fill_method(std::string_view name);

/// Options of fill_gaps.
struct FillOptions {
  FillMethod method = FillMethod::kAuto;
  /// Longest gap filled, in frames; 0: any length. Longer gaps stay gaps (reported).
  std::size_t max_gap = 0;
  /// Also fill gaps at the start or end of the take (no sample on one side), with the donor
  /// methods only (pattern, rigid, pca: the offset of the one side held); linear and spline
  /// never extrapolate.
  bool extrapolate = false;
  /// The spline runs through at most this many valid samples on each side…
  std::size_t spline_context = 8;
  /// …and needs at least this many on each side (fewer: the spline method does not apply; a
  /// quintic needs 3 at least).
  std::size_t spline_min_context = 2;
  /// 3: natural cubic spline; 5: natural quintic (C⁴; third and fourth derivatives zero at the
  /// ends of its samples), as Woltring's interpolating splines of odd degree.
  int spline_degree = 3;
  /// Markers a rigid fill uses (≥ 3), those whose distance to the gap's marker varies least.
  std::size_t rigid_markers = 3;
  /// With rigid_markers = 3: the three are the best placed of the rigid_candidates markers whose
  /// distance to the gap's marker varies least — the least predicted error at the marker, their
  /// distance s.d. (rms) times (1 + lever / spread), the lever the marker's distance from their
  /// centroid and the spread their rms distance from their best-fit line, so that three nearly
  /// collinear markers (elbow, forearm, wrist) do not leave the rotation about their line to
  /// noise. 3: the three that vary least, whatever their placing.
  std::size_t rigid_candidates = 4;
  /// A marker is on the gap marker's segment when the standard deviation of their distance over
  /// the take is at most this (metres).
  double rigid_max_distance_sd = 0.005;
  /// Frames each side of the gap whose samples train the PCA (0: the whole take).
  std::size_t pca_window = 0;
  /// Fewest frames where the gap marker and the PCA's donors are all seen (else fewer donors).
  std::size_t pca_min_frames = 20;
  /// Most training frames (evenly spaced among those available); 0: all.
  std::size_t pca_max_frames = 1000;
  /// Fraction of the (weighted, normalised) variance the kept principal components explain.
  double pca_variance = 0.999;
  /// Gløersen & Federolf's distance weighting: a donor whose mean distance from the gap's
  /// marker exceeds the nearest donor's by e weighs exp(−(e / pca_weight_distance)²) (metres).
  double pca_weight_distance = 0.5;
  /// PCA in a frame that moves with the gap marker's neighbourhood (the rigid motion of the
  /// pca_align_markers donors most rigidly coupled to it; a fourth or later only while nearly as
  /// rigidly coupled as the third), so that the components model posture rather than the body's
  /// turning; false: world coordinates, as Gløersen & Federolf.
  bool pca_local_frame = true;
  std::size_t pca_align_markers = 3;
  /// Average the distance-weighted model with an unweighted one keeping pca_ensemble_variance of
  /// the variance (false: the weighted model alone).
  bool pca_ensemble = true;
  double pca_ensemble_variance = 0.9999;
  /// Gaps of at most this duration (seconds; 0: none): the PCA prediction's error beside the gap
  /// is continued across it by a natural cubic spline through its values at up to
  /// spline_context frames each side (where the marker and the donors are seen), rather than
  /// blended linearly between the two frames next to it — on a short gap the error's drift
  /// carries on; on a long one it does not, and on slow or noisy takes it overshoots.
  double pca_continue_error_max_seconds = 0.0;
  /// auto: gaps of at most this duration (seconds: 4 frames at 60 Hz, 7 at 100 Hz) are
  /// interpolated (spline, else linear; measured better than PCA up to 4 frames at 60 Hz on
  /// every real capture of docs/mocap.md); longer ones by pca, rigid, spline, pattern or linear:
  /// the first that applies, replaced by a later one that validates clearly better (below).
  double auto_interpolation_max_seconds = 0.07;
  /// auto, longer gaps: try each method that applies on stretches of the marker's own samples
  /// beside the gap, hidden as a gap of the same length (auto_validation_windows on each side);
  /// a method later in the order replaces the choice only when its mean error there is below
  /// auto_validation_margin times the choice's. false: the first method that applies.
  bool auto_validate = true;
  double auto_validation_margin = 0.8;
  /// A later method replaces the first only when the validation hid at least this many
  /// stretches (fewer: a short take, where one stretch decides by chance).
  std::size_t auto_validation_min_stretches = 3;
  /// auto, longer gaps: the fill is then the blend w·A + (1 − w)·B of the two methods that
  /// validated best, w on a grid of tenths chosen on the validation stretches, when the blend
  /// does better there than A alone and all 2 · auto_validation_windows stretches were hidden
  /// (their errors are partly independent: on CMU 85_12's 0.5 s gaps PCA and rigid blended
  /// beat the better of the two). false: the choice alone.
  bool auto_blend = true;
  /// auto, gaps of at most this duration longer than auto_interpolation_max_seconds (seconds:
  /// 12 frames at 60 Hz): PCA is tried twice from one model, its error blended linearly and
  /// continued (pca_continue_error_max_seconds), and the validation and blend choose.
  double auto_pca_continue_error_max_seconds = 0.2;
  /// Stretches hidden on each side of the gap for the validation (one after another, 2 frames
  /// apart; a stretch where the marker is not seen throughout is skipped).
  std::size_t auto_validation_windows = 2;
  /// auto's rigid candidate: the markers whose distance to the gap's marker varies least, up to
  /// this standard deviation (metres) — looser than rigid_max_distance_sd, as the validation
  /// decides whether they are rigid enough.
  double auto_rigid_max_distance_sd = 0.05;

  /// kInvalidArgument, saying which, for rigid_markers < 3, a non-positive distance or weight,
  /// pca_variance or pca_ensemble_variance outside (0, 1], spline_min_context 0 or above
  /// spline_context, spline_degree not 3 or 5, pca_min_frames < 2, rigid_candidates < 3, a
  /// negative duration or margin, or method kNone.
  [[nodiscard]] core::Result<void> validate() const;
};

/// What became of one gap.
struct GapFill {
  std::size_t marker = 0;
  Gap gap{};
  FillMethod method = FillMethod::kNone;  ///< The method that filled it (kNone: unfilled).
  /// auto's blend (FillOptions::auto_blend): the fill is weight · method's fill + (1 − weight) ·
  /// blended_with's fill; kNone and weight 1: method's fill alone. pca with pca: its two fills
  /// of a short gap (FillOptions::auto_pca_continue_error_max_seconds).
  FillMethod blended_with = FillMethod::kNone;
  double weight = 1.0;
  std::string reason{};  ///< Why it stayed a gap (empty when filled).
  /// Markers the fill used (pattern, rigid, pca; those of both when blended).
  std::vector<std::size_t> donors{};
  [[nodiscard]] bool filled() const noexcept { return method != FillMethod::kNone; }
};

/// Every gap of every marker, marker by marker in frame order.
struct FillReport {
  std::vector<GapFill> gaps{};
  [[nodiscard]] std::size_t filled_count() const noexcept;
  /// Gaps filled by `method`.
  [[nodiscard]] std::size_t count(FillMethod method) const noexcept;
};

/// Fills the gaps of `trajectories` in place with `options.method` (auto: see FillOptions) and
/// says what filled each. A gap that the method cannot fill (too long, at an end without
/// `extrapolate`, too few samples either side, no donor seen through the gap…) stays NaN and its
/// reason is reported. Fails with kInvalidArgument when the trajectories or the options are
/// invalid. Cost: O(frames · markers) per gapped marker plus, per gap, O(f · donors²) for PCA
/// (f ≤ pca_max_frames training frames, two models); auto's validation repeats the fills on
/// four stretches beside a long gap (about 5× the cost; PCA's second fill on short gaps shares
/// its model, and the blend adds nothing noticeable).
[[nodiscard]] core::Result<FillReport> fill_gaps(MarkerTrajectories& trajectories,
                                                 const FillOptions& options = {});

}  // namespace kinema::mocap
