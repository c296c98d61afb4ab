#include "kinema/mocap/pipeline/track_take.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <utility>
#include <vector>

#include "kinema/mocap/track/runs.hpp"

namespace kinema::mocap {
namespace {

core::Error prefixed(std::string_view step, const core::Error& e) {
  return core::make_error(e.code, fmt::format("{}: {}", step, e.message), e.location);
}

}  // namespace

core::Result<void> TrackTakeOptions::validate() const {
  if (auto ok = track.validate(); !ok) return prefixed("tracking", ok.error());
  if (auto ok = labelling.validate(); !ok) return prefixed("labelling", ok.error());
  if (auto ok = label.validate(); !ok) return prefixed("labelling", ok.error());
  if (fill)
    if (auto ok = fill_options.validate(); !ok) return prefixed("gap filling", ok.error());
  return core::ok();
}

core::Result<TrackedTake> track_take(const MarkerTrajectories& points, const MarkerSetModel& model,
                                     const TrackTakeOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (auto ok = options.validate(); !ok) return ok.error();
  if (auto ok = points.validate(); !ok) return ok.error();

  // 1. Trajectories, tracked once for the whole step; the labeller judges every fragment too
  //    (min_trajectory = 1), and those no name takes are left out below min_length samples
  //    (ghost flicker).
  TrackOptions track_options = options.track;
  track_options.min_trajectory = 1;
  auto tracked = track_markers(points, track_options);
  if (!tracked) return prefixed("tracking", tracked.error());

  // 2. The seed: the set's body model fitted to the take's best frames, its vote over these
  //    trajectories (the fragments under vote_min_samples samples do not vote).
  auto seed = label_take(model, points, tracked->trajectories, options.labelling);
  if (!seed) return prefixed("labelling", seed.error());

  // 3. The seed frame's names carried along the trajectories.
  LabelOptions label_options = options.label;
  label_options.min_unnamed = std::max(label_options.min_unnamed, track_options.min_length);
  auto named = label_markers(tracked->trajectories, seed->labelling.labels, label_options);
  if (!named) return prefixed("labelling", named.error());

  TrackedTake out;
  out.seed_frame = seed->frame;
  out.seed_markers = seed->labelling.assigned;
  out.labelled = std::move(named->trajectories);
  out.trajectories = out.labelled.markers.size();
  out.named = named->labelled;
  out.swaps_repaired = tracked->swaps_repaired + named->swaps_repaired;
  out.unlabelled_points = tracked->unlabelled_points + named->unlabelled_points;
  out.filled = out.labelled;

  // 4. The named markers' interior gaps filled (donors: the named markers only; T columns are
  //    pieces of unknown markers or ghosts).
  if (options.fill) {
    const std::size_t names = seed->labelling.labels.labels.size();
    const std::size_t frames = out.labelled.frame_count();
    const std::size_t columns = out.labelled.markers.size();
    std::vector<std::string> set_names(
        out.labelled.markers.begin(),
        out.labelled.markers.begin() + static_cast<std::ptrdiff_t>(names));
    MarkerTrajectories subset = make_trajectories(std::move(set_names), frames, points.frame_rate);
    subset.times = out.labelled.times;
    for (std::size_t f = 0; f < frames; ++f)
      for (std::size_t m = 0; m < names; ++m) subset.at(f, m) = out.labelled.at(f, m);
    auto report = fill_gaps(subset, options.fill_options);
    if (!report) return prefixed("gap filling", report.error());
    out.fill = std::move(*report);
    for (std::size_t f = 0; f < frames; ++f)
      for (std::size_t m = 0; m < names && m < columns; ++m) out.filled.at(f, m) = subset.at(f, m);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace kinema::mocap
