#pragma once
/// @file
/// Marker placement after scaling, with the semantics of OpenSim's Scale tool's MarkerPlacer: the
/// static trial averaged over a time range, the model posed by marker IK on that average, then
/// every model marker not marked `fixed` moved onto its measured position, expressed in the frame
/// it is attached to. The model's bodies and joints are untouched; only marker locations change.
///
/// The steps (as OpenSim's MarkerPlacer does them):
/// - Averaging: the frames of the range are OpenSim's (opensim_frame_range: from the last frame at
///   or before the start to the first at or after the end, inclusive; every frame when no range is
///   given). Each marker's mean is over the frames where it is seen; NaN when never seen.
/// - Movement check: a marker whose positions over those frames span more than
///   max_marker_movement along an axis (the bounding box's largest side) gets a warning — OpenSim
///   warns and goes on, and so does this.
/// - The static pose: one marker-IK solve (solve_marker_ik_frame) of the averaged markers from the
///   model's default pose, with the options' marker weights and coordinate tasks.
/// - The move: each model marker that is not fixed, has a data column (match_markers) and is seen
///   in the range gets the location p_frame = ground_from_frame(q)⁻¹ · x̄ (x̄ its mean in ground),
///   so at the static pose it coincides with the measurement. Markers without weight in the IK are
///   moved too (as OpenSim). Fixed, unmatched and unseen markers keep their location (OpenSim
///   deletes the model markers its trial lacks; kinema keeps them).
/// Ground frame of the model, metres, radians, seconds.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/fit/marker_ik.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/skeleton/osim_model.hpp"

namespace kinema::fit {

/// What to do (OpenSim's MarkerPlacer properties, as plain data).
struct MarkerPlacementOptions {
  /// Seconds, inclusive, OpenSim's frame range (see the file comment); the whole trial when empty.
  std::optional<std::pair<double, double>> time_range{};
  /// The static pose's IK: marker weights (per model marker; empty: all 1), coordinate tasks (the
  /// IKTaskSet's, targets resolved), the optional floor and the solver's iterations/tolerances.
  /// The restart and smoothing settings do not apply (one frame is solved).
  MarkerIkOptions ik{};
  /// Metres: a marker whose data span more than this over the range is warned about; ≤ 0: no
  /// check (OpenSim's −1).
  double max_marker_movement = -1.0;
};

/// What happened to one model marker.
enum class MarkerPlacementOutcome : std::uint8_t {
  kMoved,   ///< Moved onto its mean measured position.
  kFixed,   ///< `fixed`: kept.
  kNoData,  ///< No data column names it: kept.
  kUnseen,  ///< Its column has no position in the range: kept.
};

/// One model marker's placement.
struct PlacedMarker {
  std::string name{};
  MarkerPlacementOutcome outcome = MarkerPlacementOutcome::kNoData;
  math::Vec3 location_before = math::Vec3::Zero();  ///< In its frame, metres.
  math::Vec3 location_after = math::Vec3::Zero();   ///< In its frame, metres.
  /// ‖location_after − location_before‖ (metres): the marker's move; 0 unless moved.
  double movement = 0.0;
  /// ‖model marker − mean measurement‖ in ground at the static pose, before the move (metres);
  /// NaN without a measurement. Equals `movement` for a moved marker.
  double pose_error = 0.0;
  /// The measurement's largest bounding-box side over the range (metres); NaN without one.
  double data_span = 0.0;
  std::size_t samples = 0;  ///< Frames averaged (0 without a measurement).
};

/// The placed model and how it came about.
struct MarkerPlacement {
  skeleton::OsimModel model;            ///< The input model with the moved markers' new locations.
  std::vector<double> q{};              ///< The static pose (per coordinate; radians, metres).
  MarkerIkFrame ik{};                   ///< The static pose's IK report (before the move).
  std::vector<PlacedMarker> markers{};  ///< Per model marker, in model order.
  std::size_t moved = 0;                ///< Markers moved.
  double mean_movement = 0.0;           ///< Over the moved markers (metres); 0 when none.
  double max_movement = 0.0;            ///< Largest move (metres).
  std::size_t first_frame = 0;          ///< The frames averaged, both included.
  std::size_t last_frame = 0;
  double time = 0.0;  ///< Seconds: the first averaged frame's time (the static pose's).
  /// Markers moving more than max_marker_movement, markers never seen in the range.
  std::vector<std::string> warnings{};
};

/// The outcome's name: "moved", "fixed", "no data", "unseen".
[[nodiscard]] std::string_view to_string(MarkerPlacementOutcome outcome) noexcept;

/// Places the model's markers on the static trial (see the file comment). Fails with
/// kInvalidArgument when the trial does not validate or has no frames, the time range is not
/// finite and increasing, the IK options do not validate for the model, max_marker_movement is
/// not finite, or no weighted model marker is seen in the range (the pose would be the default
/// one, not the subject's). Never changes bodies, joints or coordinates.
[[nodiscard]] core::Result<MarkerPlacement> place_model_markers(
    const skeleton::OsimModel& model, const mocap::MarkerTrajectories& static_trial,
    const MarkerPlacementOptions& options);

}  // namespace kinema::fit
