#pragma once
/// @file
/// Subject scaling of an OpenSim model with the semantics of OpenSim's Scale tool (its
/// ModelScaler; marker placement is a separate step): per-body scale factors from marker-pair
/// measurements on a static trial and from manual scales, in a given order, then a scaled model.
///
/// Scale factors (as OpenSim's ModelScaler computes them):
/// - Every body starts at (1, 1, 1). The steps run in `ScaleOptions::order`; a later step
///   overwrites what an earlier one set.
/// - A measurement's factor is the mean over its marker pairs of experimental / model distance.
///   The model distance is that of the two model markers in the model's default pose (couplers
///   applied). The experimental distance is the mean over the frames of the time range of the two
///   markers' distance in each frame (OpenSim averages per-frame distances, not the distance of
///   mean positions). The frames of the range are OpenSim's: from the last frame at or before the
///   start time (the first frame when none) to the first frame at or after the end time (the last
///   frame when none), inclusive. Frames where either marker is unseen (NaN) are left out.
/// - A measurement whose pair names a marker the model or the data lacks, that has no pairs, or
///   whose markers are never both seen in the range is not used (OpenSim prints a warning and
///   goes on): it is reported in `ScaleFactors::measurements` with the reason.
/// - A measurement sets its factor on the listed axes of each listed body (bodies the model lacks
///   are ignored, with a warning); a manual scale sets all three factors of its body.
///
/// Scaling a model (OpenSim's Model::scale without muscles, geometry or wrap objects):
/// - every offset frame's translation (joint frames and other PhysicalOffsetFrames) is multiplied
///   component-wise by the factors of the body it is fixed to; orientations are kept;
/// - every marker's location by its body's factors; every mass centre by its body's factors;
/// - a CustomJoint's translation functions (TransformAxis 4–6) are multiplied by the sum of the
///   parent body's factors weighted by the axis' absolute components (a MultiplierFunction), except
///   a bare LinearFunction of slope 1 and intercept 0, which is a degree of freedom; this is how
///   the knee's spline-driven translation follows the femur's size. Other joint types keep theirs.
/// - masses and inertias: see ScaleOptions::preserve_mass_distribution and subject_mass.
/// Lengths in metres, masses in kilograms, inertias kg·m² about the mass centre in body axes.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/skeleton/osim_model.hpp"

namespace kinema::fit {

/// One measurement: the mean distance ratio of its marker pairs scales the listed body axes.
struct ScaleMeasurement {
  std::string name{};
  /// Model marker names; the data columns are found by match_markers.
  std::vector<std::pair<std::string, std::string>> marker_pairs{};
  /// A body and which of its axes (x, y, z) the measurement scales.
  struct BodyAxes {
    std::string body{};
    std::array<bool, 3> axes{{true, true, true}};
  };
  std::vector<BodyAxes> bodies{};
};

/// A manual scale: the three factors of one body.
struct ManualScale {
  std::string body{};
  math::Vec3 factors = math::Vec3::Ones();
};

/// A step of the scaling order.
enum class ScaleStep : std::uint8_t { kMeasurements, kManualScale };

/// What to scale and how (OpenSim's ModelScaler properties, as plain data).
struct ScaleOptions {
  std::vector<ScaleStep> order{ScaleStep::kMeasurements, ScaleStep::kManualScale};
  std::vector<ScaleMeasurement> measurements{};  ///< Only the applied ones.
  std::vector<ManualScale> manual_scales{};      ///< Only the applied ones.
  /// Seconds, inclusive (see the file comment); the whole trial when empty.
  std::optional<std::pair<double, double>> time_range{};
  /// False: each body's mass is multiplied by |sx sy sz| and its inertia follows its new size and
  /// mass (uniform factors: I · m'/m · s²; otherwise OpenSim's cylinder rule: the smallest
  /// principal moment's axis is the cylinder's, radius and length rescaled, products of inertia by
  /// the two factors and the mass ratio). True: masses and inertias are kept (as OpenSim 4.0 did,
  /// and the reference outputs of gait2354 show), apart from the subject mass below.
  bool preserve_mass_distribution = false;
  /// With preserve_mass_distribution: let the inertias follow the new size at the kept mass, as
  /// later OpenSim 4 releases do (Model::scale always updates inertias there). Off by default.
  bool preserved_inertia_follows_size = false;
  /// Kilograms: when positive, every body's mass and inertia are finally multiplied by
  /// subject_mass / (the model's total mass after the step above), so the model weighs it.
  double subject_mass = -1.0;
};

/// One marker pair of a measurement, as measured.
struct MeasuredPair {
  std::string first{};
  std::string second{};
  double model_distance = 0.0;         ///< Metres, default pose.
  double experimental_distance = 0.0;  ///< Metres, mean over the frames used.
  std::size_t frames = 0;              ///< Frames averaged.
};

/// A measurement's outcome.
struct MeasurementResult {
  std::string name{};
  bool used = false;  ///< False: the factor was not applied (see reason).
  /// Mean of experimental / model distance over the pairs; NaN when not used.
  double factor = 1.0;
  std::vector<MeasuredPair> pairs{};
  std::string reason{};  ///< Why it was not used; empty when used.
};

/// Per-body factors and the measurements behind them.
struct ScaleFactors {
  std::vector<std::string> bodies{};  ///< The model's body names (ground first).
  std::vector<math::Vec3> factors{};  ///< Per body, (x, y, z); the ground's is (1, 1, 1).
  std::vector<MeasurementResult> measurements{};  ///< Those run, in the options' order.
  std::vector<std::string> warnings{};  ///< Bodies named by measurements or manual scales the
                                        ///< model lacks, measurements not used.
  /// The frames measured (when measurements ran): first_frame to last_frame, both included.
  std::size_t first_frame = 0;
  std::size_t last_frame = 0;
};

/// The model with `markers` put on it as OpenSim's Model::updateMarkerSet does (a marker set file
/// of the Scale setup): a model marker of the same name as a new one is removed, then the new
/// markers are appended in their order. Fails as OsimModel::build (e.g. a frame out of range).
[[nodiscard]] core::Result<skeleton::OsimModel> update_marker_set(
    const skeleton::OsimModel& model, std::span<const skeleton::OsimMarker> markers);

/// The frames OpenSim's MarkerData::findFrameRange picks for [start, end] (see the file comment),
/// as inclusive indices. Fails with kInvalidArgument when there are no frames or start > end.
[[nodiscard]] core::Result<std::pair<std::size_t, std::size_t>> opensim_frame_range(
    std::span<const double> times, double start, double end);

/// Computes every body's scale factors (see the file comment). `static_trial` is needed only when
/// the order has a measurements step with measurements (an empty trial is refused then). Fails
/// with kInvalidArgument when the trial does not validate, the time range is not finite and
/// increasing, or a manual factor or a computed one is not finite and positive. Measurements that
/// cannot be taken are reported, not failed (as OpenSim).
[[nodiscard]] core::Result<ScaleFactors> compute_scale_factors(
    const skeleton::OsimModel& model, const mocap::MarkerTrajectories& static_trial,
    const ScaleOptions& options);

/// The model scaled by per-body factors (`factors`, one per body of `model`, ground included)
/// with the mass rules of `options` (see the file comment). Names, coordinates, couplers,
/// rotations and marker `fixed` flags are kept. Fails with kInvalidArgument when the factor count
/// differs from the bodies', a factor is not finite and positive, or the subject mass is given and
/// the model has no mass.
[[nodiscard]] core::Result<skeleton::OsimModel> scale_model(const skeleton::OsimModel& model,
                                                            std::span<const math::Vec3> factors,
                                                            const ScaleOptions& options);

}  // namespace kinema::fit
