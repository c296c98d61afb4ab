#pragma once
// Registration of the `kinema` commands. Internal to the cli library.

#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace CLI {
class App;
}

namespace kinema::cli::detail {

struct CommandContext {
  std::istream& in;
  std::ostream& out;
  std::ostream& err;
};

/// Collects output lines and writes them in blocks of about 64 KiB (one stream write per block,
/// not per line). flush() writes the rest; call it before reporting an error so that the lines
/// before it are out.
class LineWriter {
 public:
  explicit LineWriter(std::ostream& out) : out_(out) {}
  LineWriter(const LineWriter&) = delete;
  LineWriter& operator=(const LineWriter&) = delete;
  ~LineWriter() { flush(); }
  void line(std::string_view text) {
    buffer_.append(text);
    buffer_.push_back('\n');
    if (buffer_.size() > (1U << 16)) flush();
  }
  void flush() {
    out_ << buffer_;
    out_.flush();
    buffer_.clear();
  }

 private:
  std::ostream& out_;
  std::string buffer_;
};

/// Registers `rot convert` and `rot interpolate` under `app`; the chosen command's action is stored
/// in `action` and run after parsing.
void add_rot_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action);
/// Registers `anim sample` and `anim reduce`.
void add_anim_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action);
/// Registers `path frames`.
void add_path_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action);
/// Registers `bvh info`, `bvh fk`, `bvh roles` and `convert`.
void add_bvh_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action);
/// Registers `roles` under the `bvh` group (roles_command.cpp).
void add_bvh_roles_command(CLI::App& bvh, const CommandContext& context,
                           std::function<int()>& action);
/// Registers `ik two-link`, `ik solve` and `ik workspace`.
void add_ik_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action);
/// Registers `mocap triangulate` (and the calibration commands).
void add_mocap_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action);
/// Registers `trc info` and `trc convert` (trc_commands.cpp).
void add_trc_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action);
/// Registers `c3d info` and `c3d analog`.
void add_c3d_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action);
/// True for a path ending in .c3d or .trc (any case): marker trajectories, not a BVH motion.
bool is_marker_file(std::string_view path);
/// `kinema convert` for marker files: C3D or TRC in, C3D (float, or integer when `integer`) or
/// TRC out (in the input's unit).
int run_marker_convert(const std::string& input, const std::string& output, bool integer,
                       const CommandContext& context);
/// Registers `demo`.
void add_demo_command(CLI::App& app, const CommandContext& context, std::function<int()>& action);

}  // namespace kinema::cli::detail
