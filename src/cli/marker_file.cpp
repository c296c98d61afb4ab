// The mocap commands' marker files (marker_file.hpp).
#include "marker_file.hpp"

#include <fmt/format.h>

#include <ostream>
#include <utility>

#include "command_support.hpp"

namespace kinema::cli::detail {

core::Result<MarkerFile> read_marker_file(const std::string& path, std::string_view who,
                                          const CommandContext& context) {
  MarkerFile m;
  if (lower_extension(path) == ".c3d") {
    auto f = io::read_c3d(path);
    if (!f) return f.error();
    for (const auto& w : f->warnings) context.err << who << path << ": " << w << '\n';
    auto t = io::trajectories_of(*f);
    if (!t) return t.error();
    m.c3d = true;
    m.file = std::move(*f);
    m.c3d_trajectories = std::move(*t);
    return m;
  }
  if (lower_extension(path) != ".trc")
    return core::invalid_argument(fmt::format("'{}' is not a .trc or .c3d file", path));
  auto trc = io::read_trc(path);
  if (!trc) return trc.error();
  m.trc = std::move(*trc);
  return m;
}

core::Result<void> write_marker_file(MarkerFile& m, const std::string& input,
                                     const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != ".trc" && ext != ".c3d")
    return core::invalid_argument(
        fmt::format("the output must be a .trc or .c3d file, not '{}'", path));
  if (ext == ".c3d") {
    if (!m.c3d) return io::write_c3d(path, io::c3d_of(m.trc.trajectories, m.trc.units));
    const mocap::MarkerTrajectories& t = m.c3d_trajectories;
    const double scale = io::c3d_unit_scale(m.file.point_units);
    for (std::size_t i = 0; i < t.positions.size(); ++i) {
      const bool was_valid = m.file.points[i].allFinite();
      m.file.points[i] = t.positions[i] / scale;
      if (!was_valid && t.positions[i].allFinite()) {
        m.file.residuals[i] = 0.0F;
        m.file.camera_masks[i] = 0;
      }
    }
    return io::write_c3d(path, m.file);
  }
  if (!m.c3d) return io::write_trc(path, m.trc);
  io::TrcData trc = io::trc_of(m.c3d_trajectories, input);
  if (io::trc_unit_scale(m.file.point_units) > 0.0) trc.units = m.file.point_units;
  return io::write_trc(path, trc);
}

}  // namespace kinema::cli::detail
