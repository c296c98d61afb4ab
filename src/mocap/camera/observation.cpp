#include "kinema/mocap/camera/observation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

namespace kinema::mocap {
namespace {

core::Result<void> check_names(const std::vector<std::string>& names, const char* what) {
  std::set<std::string_view> seen;
  for (const std::string& n : names) {
    if (n.empty()) return core::invalid_argument(fmt::format("a {} name is empty", what));
    if (!seen.insert(n).second)
      return core::invalid_argument(fmt::format("the {} '{}' is listed twice", what, n));
  }
  return core::ok();
}

}  // namespace

core::Result<void> TakeObservations::validate() const {
  if (!(frame_rate >= 0.0) || !std::isfinite(frame_rate))
    return core::invalid_argument("the frame rate must be finite and not negative");
  KINEMA_TRY(check_names(cameras, "camera"));
  KINEMA_TRY(check_names(markers, "marker"));
  const auto n_cameras = static_cast<int>(cameras.size());
  const auto n_markers = static_cast<int>(markers.size());
  std::vector<char> seen;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (labelled()) seen.assign(cameras.size() * markers.size(), 0);
    for (const Observation& o : frames[f]) {
      if (o.camera < 0 || o.camera >= n_cameras)
        return core::invalid_argument(
            fmt::format("frame {}: an observation's camera {} is not one of the {} cameras", f,
                        o.camera, n_cameras));
      const std::string& camera = cameras[static_cast<std::size_t>(o.camera)];
      if (!o.pixel.allFinite())
        return core::invalid_argument(
            fmt::format("frame {}, camera '{}': a pixel is not finite", f, camera));
      if (!(o.weight >= 0.0) || !std::isfinite(o.weight))
        return core::invalid_argument(fmt::format(
            "frame {}, camera '{}': a confidence is not finite and non-negative", f, camera));
      if (!labelled()) {
        if (o.marker != kUnlabelled)
          return core::invalid_argument(fmt::format(
              "frame {}, camera '{}': a labelled observation among unlabelled ones", f, camera));
        continue;
      }
      if (o.marker < 0 || o.marker >= n_markers)
        return core::invalid_argument(
            fmt::format("frame {}, camera '{}': marker {} is not one of the {} markers", f, camera,
                        o.marker, n_markers));
      char& twice = seen[static_cast<std::size_t>(o.camera) * markers.size() +
                         static_cast<std::size_t>(o.marker)];
      if (twice)
        return core::invalid_argument(
            fmt::format("frame {}, camera '{}': marker '{}' is observed twice", f, camera,
                        markers[static_cast<std::size_t>(o.marker)]));
      twice = 1;
    }
  }
  return core::ok();
}

core::Result<int> find_camera(std::span<const Camera> rig, std::string_view name,
                              const core::SourceLocation& where) {
  for (std::size_t i = 0; i < rig.size(); ++i)
    if (rig[i].name == name) return static_cast<int>(i);
  std::string names;
  for (std::size_t i = 0; i < rig.size() && i < 8; ++i)
    names += fmt::format("{}{}", i == 0 ? "" : ", ", rig[i].name);
  if (rig.size() > 8) names += ", …";
  return core::invalid_argument(fmt::format("camera '{}' is not in the rig ({})", name, names),
                                where);
}

core::Result<TakeObservations> to_rig_order(const TakeObservations& observations,
                                            std::span<const Camera> rig,
                                            const core::SourceLocation& where) {
  std::vector<int> index(observations.cameras.size(), 0);
  for (std::size_t c = 0; c < observations.cameras.size(); ++c) {
    auto i = find_camera(rig, observations.cameras[c], where);
    if (!i) return i.error();
    index[c] = *i;
  }
  TakeObservations out;
  out.frame_rate = observations.frame_rate;
  out.markers = observations.markers;
  out.cameras.reserve(rig.size());
  for (const Camera& c : rig) out.cameras.push_back(c.name);
  out.frames.reserve(observations.frames.size());
  for (const ObservationFrame& frame : observations.frames) {
    ObservationFrame moved = frame;
    for (Observation& o : moved) {
      if (o.camera < 0 || static_cast<std::size_t>(o.camera) >= index.size())
        return core::invalid_argument(
            fmt::format("an observation's camera {} is not one of the {} cameras", o.camera,
                        index.size()),
            where);
      o.camera = index[static_cast<std::size_t>(o.camera)];
    }
    std::stable_sort(moved.begin(), moved.end(), [](const Observation& a, const Observation& b) {
      return a.camera < b.camera;
    });
    out.frames.push_back(std::move(moved));
  }
  return out;
}

std::vector<math::Vec2> camera_pixels(std::span<const Observation> frame, int camera) {
  std::vector<math::Vec2> out;
  for (const Observation& o : frame)
    if (o.camera == camera) out.push_back(o.pixel);
  return out;
}

}  // namespace kinema::mocap
