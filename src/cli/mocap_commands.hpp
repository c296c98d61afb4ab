#pragma once
// Registration of the `kinema mocap …` commands (internal to the cli library): one function per
// file, called by add_mocap_commands (mocap_commands.cpp).
#include <functional>

#include "rot_commands.hpp"

namespace CLI {
class App;
}

namespace kinema::cli::detail {

/// `mocap calibrate points | planar | wand` (calibrate_commands.cpp).
void add_calibrate_commands(CLI::App& mocap, const CommandContext& context,
                            std::function<int()>& action);
/// `mocap simulate` (simulate_command.cpp).
void add_simulate_command(CLI::App& mocap, const CommandContext& context,
                          std::function<int()>& action);
/// `mocap detect` and `mocap reconstruct` (capture_commands.cpp).
void add_capture_commands(CLI::App& mocap, const CommandContext& context,
                          std::function<int()>& action);
/// `mocap fill` and `mocap filter` (fill_filter_commands.cpp).
void add_fill_filter_commands(CLI::App& mocap, const CommandContext& context,
                              std::function<int()>& action);

/// `mocap track` (track_command.cpp).
void add_track_command(CLI::App& mocap, const CommandContext& context,
                       std::function<int()>& action);

/// `osim info` (osim_command.cpp): a top-level group, registered by kinema::cli::run.
void add_osim_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action);
/// The top-level `fit` group (fit_commands.cpp): `fit ik` there and `fit scale` through
/// add_fit_scale_command (fit_scale_command.cpp); registered by kinema::cli::run.
void add_fit_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action);
void add_fit_scale_command(CLI::App& fit, const CommandContext& context,
                           std::function<int()>& action);

}  // namespace kinema::cli::detail
