#include "kinema/mocap/track/label_template.hpp"

#include <fmt/format.h>

#include <set>
#include <string_view>

#include "kinema/mocap/track/runs.hpp"

namespace kinema::mocap {

core::Result<void> LabelTemplate::validate() const {
  if (labels.size() != positions.size())
    return core::invalid_argument(fmt::format("the template has {} labels but {} positions",
                                              labels.size(), positions.size()));
  std::set<std::string_view> seen;
  std::size_t finite = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i].empty()) return core::invalid_argument("a template label is empty");
    if (!seen.insert(labels[i]).second)
      return core::invalid_argument(fmt::format("the template lists '{}' twice", labels[i]));
    finite += is_valid_sample(positions[i]) ? 1 : 0;
  }
  if (finite < 3)
    return core::invalid_argument(fmt::format(
        "the template frame holds {} seen markers; matching its structure needs at least 3",
        finite));
  return core::ok();
}

std::optional<std::size_t> first_complete_frame(const MarkerTrajectories& trajectories) {
  const std::size_t markers = trajectories.markers.size();
  for (std::size_t f = 0; f < trajectories.frame_count(); ++f) {
    bool complete = true;
    for (std::size_t m = 0; m < markers && complete; ++m)
      complete = is_valid_sample(trajectories.at(f, m));
    if (complete) return f;
  }
  return std::nullopt;
}

core::Result<LabelTemplate> template_from_frame(const MarkerTrajectories& trajectories,
                                                std::optional<std::size_t> frame) {
  const std::size_t frames = trajectories.frame_count();
  const std::size_t markers = trajectories.markers.size();
  if (trajectories.positions.size() != frames * markers)
    return core::invalid_argument(fmt::format("{} positions for {} frames of {} markers",
                                              trajectories.positions.size(), frames, markers));
  if (frame && *frame >= frames)
    return core::invalid_argument(
        fmt::format("template frame {} is out of range: the take has {} frames", *frame, frames));
  if (!frame) {
    frame = first_complete_frame(trajectories);
    if (!frame) {
      std::size_t best = 0;
      std::size_t best_seen = 0;
      for (std::size_t f = 0; f < frames; ++f) {
        std::size_t seen = 0;
        for (std::size_t m = 0; m < markers; ++m) seen += is_valid_sample(trajectories.at(f, m));
        if (seen > best_seen) {
          best_seen = seen;
          best = f;
        }
      }
      return core::invalid_argument(fmt::format(
          "no frame holds all {} template markers; frame {} holds the most ({}): pass it as the "
          "template frame",
          markers, best, best_seen));
    }
  }
  LabelTemplate out;
  out.labels = trajectories.markers;
  out.positions.reserve(markers);
  for (std::size_t m = 0; m < markers; ++m) out.positions.push_back(trajectories.at(*frame, m));
  if (auto ok = out.validate(); !ok) return ok.error();
  return out;
}

}  // namespace kinema::mocap
