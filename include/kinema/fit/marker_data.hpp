#pragma once
/// @file
/// Marker data meets a model: which trajectory column is which model marker, and a static trial's
/// mean marker positions. Both the subject calibration (scaling, marker placement) and marker
/// inverse kinematics start here. World frame, metres, seconds.
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"

namespace kinema::fit {

/// Which data column is which model marker (indices into the two name lists; -1: none).
struct MarkerCorrespondence {
  std::vector<int> column_of_model{};  ///< Per model marker, its data column or -1.
  std::vector<int> model_of_column{};  ///< Per data column, its model marker or -1.
  /// Model markers no column names (in model order), and data columns no model marker names.
  std::vector<std::string> model_only{};
  std::vector<std::string> data_only{};

  /// Number of model markers that have a data column.
  [[nodiscard]] std::size_t matched() const noexcept;
};

/// Matches model marker names to data column names: exactly first; then, for names still unmatched,
/// case-insensitively and ignoring a subject prefix in the data ("Subject:LASI" is LASI, as Vicon
/// writes labels), when that match is unique both ways. Never fails; names repeated in one list
/// match at their first occurrence only.
[[nodiscard]] MarkerCorrespondence match_markers(std::span<const std::string> model_markers,
                                                 std::span<const std::string> data_columns);

/// The mean position of every marker over the frames whose time lies in `time_range` (seconds,
/// inclusive; the whole take when empty), over the frames where the marker is seen; NaN for a
/// marker never seen there. Also returns how many frames each mean averages. Fails with
/// kInvalidArgument when `trajectories` does not validate, the range is not finite and increasing,
/// or no frame lies in it.
struct MeanMarkers {
  std::vector<math::Vec3> positions{};  ///< Per marker column (metres).
  std::vector<std::size_t> samples{};   ///< Per marker column, frames averaged.
  std::size_t first_frame = 0;          ///< The frames of the range: [first_frame, end_frame).
  std::size_t end_frame = 0;
};
[[nodiscard]] core::Result<MeanMarkers> mean_marker_positions(
    const mocap::MarkerTrajectories& trajectories,
    std::optional<std::pair<double, double>> time_range = std::nullopt);

}  // namespace kinema::fit
