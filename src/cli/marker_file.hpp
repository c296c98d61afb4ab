#pragma once
// A marker file as the mocap commands read and write it (internal to the cli library): TRC or C3D
// by extension, trajectories in metres inside, and what writing it back in the same format needs
// (a C3D keeps its parameters, analog channels and events).
#include <string>
#include <string_view>

#include "rot_commands.hpp"

#include "kinema/core/result.hpp"
#include "kinema/io/c3d.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"

namespace kinema::cli::detail {

/// A marker file as read: its trajectories (metres) and, for a C3D, the whole file.
struct MarkerFile {
  bool c3d = false;
  io::TrcData trc{};   ///< when !c3d (the trajectories live in trc.trajectories)
  io::C3dFile file{};  ///< when c3d
  mocap::MarkerTrajectories c3d_trajectories{};
  [[nodiscard]] mocap::MarkerTrajectories& trajectories() {
    return c3d ? c3d_trajectories : trc.trajectories;
  }
  [[nodiscard]] const mocap::MarkerTrajectories& trajectories() const {
    return c3d ? c3d_trajectories : trc.trajectories;
  }
  /// The file's length unit ("mm", "m", …), kept for the output.
  [[nodiscard]] std::string units() const { return c3d ? file.point_units : trc.units; }
};

/// Reads a .trc or .c3d file (by its extension, any case); a C3D's reader warnings go to the error
/// stream as "<who><path>: <warning>" lines. Fails as io::read_trc / io::read_c3d /
/// io::trajectories_of do, and with kInvalidArgument "'<path>' is not a .trc or .c3d file".
[[nodiscard]] core::Result<MarkerFile> read_marker_file(const std::string& path,
                                                        std::string_view who,
                                                        const CommandContext& context);

/// Writes the (changed) trajectories of `m` to `path` as TRC or C3D by its extension, in the
/// input's unit, atomically; a C3D input keeps its parameters, analog channels and events, and a
/// sample that was invalid and now holds a point gets residual 0 and camera mask 0. `input` names
/// the source in the TRC header. Fails with kInvalidArgument for another extension, else as the
/// writers do.
[[nodiscard]] core::Result<void> write_marker_file(MarkerFile& m, const std::string& input,
                                                   const std::string& path);

}  // namespace kinema::cli::detail
