#include "kinema/fit/marker_placer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "kinema/fit/marker_data.hpp"
#include "kinema/fit/scale.hpp"
#include "kinema/math/rigid_transform.hpp"

namespace kinema::fit {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

std::string_view to_string(MarkerPlacementOutcome outcome) noexcept {
  switch (outcome) {
    case MarkerPlacementOutcome::kMoved:
      return "moved";
    case MarkerPlacementOutcome::kFixed:
      return "fixed";
    case MarkerPlacementOutcome::kNoData:
      return "no data";
    case MarkerPlacementOutcome::kUnseen:
      return "unseen";
  }
  return "unknown";
}

core::Result<MarkerPlacement> place_model_markers(const skeleton::OsimModel& model,
                                                  const mocap::MarkerTrajectories& static_trial,
                                                  const MarkerPlacementOptions& options) {
  if (auto v = static_trial.validate(); !v) {
    return v.error();
  }
  if (static_trial.frame_count() == 0) {
    return core::invalid_argument("the static trial has no frames");
  }
  if (!std::isfinite(options.max_marker_movement)) {
    return core::invalid_argument("max_marker_movement must be finite (≤ 0: no check)");
  }
  if (auto v = options.ik.validate(model); !v) {
    return v.error();
  }
  std::size_t first = 0;
  std::size_t last = static_trial.frame_count() - 1;
  if (options.time_range) {
    const auto [start, end] = *options.time_range;
    if (!std::isfinite(start) || !std::isfinite(end) || !(start < end)) {
      return core::invalid_argument(fmt::format(
          "the placement time range [{}, {}] s must be finite and increasing", start, end));
    }
    auto range = opensim_frame_range(static_trial.times, start, end);
    if (!range) {
      return range.error();
    }
    first = range->first;
    last = range->second;
  }

  // The average of each data column over the range, and its bounding box.
  const std::size_t columns = static_trial.markers.size();
  std::vector<math::Vec3> mean(columns, math::Vec3::Zero());
  std::vector<math::Vec3> lo(columns,
                             math::Vec3::Constant(std::numeric_limits<double>::infinity()));
  std::vector<math::Vec3> hi(columns,
                             math::Vec3::Constant(-std::numeric_limits<double>::infinity()));
  std::vector<std::size_t> samples(columns, 0);
  for (std::size_t f = first; f <= last; ++f) {
    for (std::size_t c = 0; c < columns; ++c) {
      const math::Vec3& p = static_trial.at(f, c);
      if (!p.allFinite()) {
        continue;
      }
      mean[c] += p;
      lo[c] = lo[c].cwiseMin(p);
      hi[c] = hi[c].cwiseMax(p);
      ++samples[c];
    }
  }
  for (std::size_t c = 0; c < columns; ++c) {
    if (samples[c] > 0) {
      mean[c] /= static_cast<double>(samples[c]);
    } else {
      mean[c] = math::Vec3::Constant(kNaN);
    }
  }

  const auto model_markers = model.markers();
  std::vector<std::string> model_names;
  model_names.reserve(model_markers.size());
  for (const auto& m : model_markers) {
    model_names.push_back(m.name);
  }
  const MarkerCorrespondence match = match_markers(model_names, static_trial.markers);

  std::vector<math::Vec3> measured(model_markers.size(), math::Vec3::Constant(kNaN));
  std::size_t weighted_seen = 0;
  for (std::size_t m = 0; m < model_markers.size(); ++m) {
    const int c = match.column_of_model[m];
    if (c < 0) {
      continue;
    }
    measured[m] = mean[static_cast<std::size_t>(c)];
    const double w = options.ik.marker_weights.empty() ? 1.0 : options.ik.marker_weights[m];
    if (w > 0.0 && measured[m].allFinite()) {
      ++weighted_seen;
    }
  }
  if (weighted_seen == 0) {
    return core::invalid_argument(fmt::format(
        "no weighted model marker is seen in the static trial's frames {}..{}: the static pose "
        "cannot be solved",
        first, last));
  }

  // The static pose.
  std::vector<double> q = model.default_coordinates();
  MarkerIkScratch scratch = make_marker_ik_scratch(model, options.ik);
  const MarkerIkFrame ik = solve_marker_ik_frame(model, measured, q, options.ik, scratch);

  std::vector<math::RigidTransform> ground_from_body(model.bodies().size());
  skeleton::osim_forward_kinematics(model, q, ground_from_body);
  std::vector<math::Vec3> at_pose(model_markers.size());
  skeleton::osim_marker_positions(model, ground_from_body, at_pose);

  skeleton::OsimModelDesc desc = model.description();
  std::vector<PlacedMarker> placed;
  placed.reserve(model_markers.size());
  std::vector<std::string> warnings;
  std::size_t moved = 0;
  double sum = 0.0;
  double largest = 0.0;
  for (std::size_t m = 0; m < model_markers.size(); ++m) {
    const skeleton::OsimMarker& marker = model_markers[m];
    PlacedMarker out{.name = marker.name,
                     .outcome = MarkerPlacementOutcome::kNoData,
                     .location_before = marker.location,
                     .location_after = marker.location,
                     .movement = 0.0,
                     .pose_error = kNaN,
                     .data_span = kNaN,
                     .samples = 0};
    const int c = match.column_of_model[m];
    if (c >= 0) {
      const auto column = static_cast<std::size_t>(c);
      out.samples = samples[column];
      if (samples[column] > 0) {
        out.data_span = (hi[column] - lo[column]).maxCoeff();
        out.pose_error = (at_pose[m] - measured[m]).norm();
        if (options.max_marker_movement > 0.0 && out.data_span > options.max_marker_movement) {
          warnings.push_back(fmt::format(
              "marker {} moves {:.6g} m in the static trial's frames {}..{} (max_marker_movement "
              "{:.6g} m)",
              marker.name, out.data_span, first, last, options.max_marker_movement));
        }
      } else {
        warnings.push_back(
            fmt::format("marker {} is not seen in the static trial's frames {}..{}: not placed",
                        marker.name, first, last));
      }
    }
    if (marker.fixed) {
      out.outcome = MarkerPlacementOutcome::kFixed;
    } else if (c >= 0 && out.samples == 0) {
      out.outcome = MarkerPlacementOutcome::kUnseen;
    } else if (c >= 0) {
      const math::RigidTransform ground_from_frame =
          skeleton::osim_ground_from_frame(model, ground_from_body, marker.frame);
      out.location_after = ground_from_frame.inverse().apply(measured[m]);
      out.movement = (out.location_after - out.location_before).norm();
      out.outcome = MarkerPlacementOutcome::kMoved;
      desc.markers[m].location = out.location_after;
      ++moved;
      sum += out.movement;
      largest = std::max(largest, out.movement);
    }
    placed.push_back(std::move(out));
  }
  auto built = skeleton::OsimModel::build(std::move(desc));
  if (!built) {
    return built.error();
  }
  return MarkerPlacement{.model = std::move(*built),
                         .q = std::move(q),
                         .ik = ik,
                         .markers = std::move(placed),
                         .moved = moved,
                         .mean_movement = moved > 0 ? sum / static_cast<double>(moved) : 0.0,
                         .max_movement = largest,
                         .first_frame = first,
                         .last_frame = last,
                         .time = static_trial.times[first],
                         .warnings = std::move(warnings)};
}

}  // namespace kinema::fit
