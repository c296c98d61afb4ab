#pragma once
/// @file
/// A labelling template: named marker positions of one frame of a subject (a static trial, a
/// labelled frame of the same take, or the frame a marker set's body model produced). Tracking
/// carries these names onto unlabelled trajectories by matching the template's rigid structure.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"

namespace kinema::mocap {

/// Names and positions (world frame, metres) of labelled markers in one frame. A position with a
/// non-finite coordinate means "this marker was not seen in the template frame": it keeps its
/// name (and its place in the output order) but gives no geometry.
struct LabelTemplate {
  std::vector<std::string> labels{};
  std::vector<math::Vec3> positions{};  ///< One per label.

  /// kInvalidArgument, saying which, when the sizes differ, a label is empty or repeated, or
  /// fewer than three positions are finite (no rigid structure to match).
  [[nodiscard]] core::Result<void> validate() const;
};

/// The first frame of `trajectories` where every marker is seen, or nullopt when there is none.
[[nodiscard]] std::optional<std::size_t> first_complete_frame(
    const MarkerTrajectories& trajectories);

/// The template of frame `frame` of labelled trajectories (every marker, in column order), or, when
/// `frame` is nullopt, of the first frame where all its markers are seen. Fails with
/// kInvalidArgument when the frame is out of range, when no frame holds every marker (naming the
/// frame that holds most, so that the caller can pass it), or as LabelTemplate::validate does.
[[nodiscard]] core::Result<LabelTemplate> template_from_frame(
    const MarkerTrajectories& trajectories, std::optional<std::size_t> frame = std::nullopt);

}  // namespace kinema::mocap
