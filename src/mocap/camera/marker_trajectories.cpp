#include "kinema/mocap/camera/marker_trajectories.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <set>
#include <string_view>
#include <utility>

#include "kinema/core/assert.hpp"

namespace kinema::mocap {

core::Result<void> MarkerTrajectories::validate() const {
  if (!(frame_rate > 0.0) || !std::isfinite(frame_rate))
    return core::invalid_argument("the frame rate must be positive and finite");
  std::set<std::string_view> seen;
  for (const std::string& m : markers) {
    if (m.empty()) return core::invalid_argument("a marker name is empty");
    if (!seen.insert(m).second)
      return core::invalid_argument(fmt::format("the marker '{}' is listed twice", m));
  }
  for (std::size_t f = 0; f < times.size(); ++f)
    if (!std::isfinite(times[f]))
      return core::invalid_argument(fmt::format("the time of frame {} is not finite", f));
  if (positions.size() != times.size() * markers.size())
    return core::invalid_argument(fmt::format("{} positions for {} frames of {} markers",
                                              positions.size(), times.size(), markers.size()));
  return core::ok();
}

MarkerTrajectories make_trajectories(std::vector<std::string> markers, std::size_t frame_count,
                                     double frame_rate) {
  KINEMA_ASSERT(frame_rate > 0.0, "make_trajectories needs a positive frame rate");
  MarkerTrajectories out;
  out.frame_rate = frame_rate;
  out.markers = std::move(markers);
  out.times.resize(frame_count);
  for (std::size_t f = 0; f < frame_count; ++f) out.times[f] = static_cast<double>(f) / frame_rate;
  out.positions.assign(frame_count * out.markers.size(),
                       math::Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  return out;
}

}  // namespace kinema::mocap
