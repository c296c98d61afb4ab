#include "kinema/cli/app.hpp"

#include <exception>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mocap_commands.hpp"
#include "rot_commands.hpp"

#include "kinema/core/version.hpp"

namespace kinema::cli {

int run(std::span<const std::string> args, std::istream& in, std::ostream& out, std::ostream& err) {
  try {
    CLI::App app{"kinema: computer animation and optical motion capture toolkit", "kinema"};
    app.set_version_flag("--version", std::string(kVersionString));
    app.require_subcommand(1);
    app.footer("Errors are one line on stderr and exit status 2. See docs/cli.md.");
    std::function<int()> action;
    const detail::CommandContext context{in, out, err};
    detail::add_rot_commands(app, context, action);
    detail::add_anim_commands(app, context, action);
    detail::add_path_commands(app, context, action);
    detail::add_bvh_commands(app, context, action);
    detail::add_c3d_commands(app, context, action);
    detail::add_ik_commands(app, context, action);
    detail::add_mocap_commands(app, context, action);
    detail::add_trc_commands(app, context, action);
    detail::add_osim_commands(app, context, action);
    detail::add_fit_commands(app, context, action);
    detail::add_demo_command(app, context, action);

    std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 wants them reversed
    try {
      app.parse(reversed);
    } catch (const CLI::ParseError& e) {
      if (e.get_exit_code() == 0) {  // --help, --version
        return app.exit(e, out, err);
      }
      std::string message = e.what();
      for (char& ch : message) {
        if (ch == '\n') ch = ' ';
      }
      err << "kinema: " << message << " (see kinema --help)\n";
      return kExitUsage;
    }
    if (!action) {
      err << "kinema: no command given (see kinema --help)\n";
      return kExitUsage;
    }
    return action();
  } catch (const std::exception& e) {
    err << "kinema: internal error: " << e.what() << '\n';
    return kExitUsage;
  } catch (...) {
    err << "kinema: internal error\n";
    return kExitUsage;
  }
}

}  // namespace kinema::cli
