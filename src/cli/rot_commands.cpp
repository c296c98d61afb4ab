#include "rot_commands.hpp"

#include <fmt/format.h>

#include <istream>
#include <memory>
#include <ostream>

#include <CLI/CLI.hpp>

#include "kinema/cli/app.hpp"
#include "kinema/cli/rotation_text.hpp"
#include "kinema/math/euler.hpp"
#include "kinema/math/interpolation.hpp"
#include "kinema/math/quaternion.hpp"

namespace kinema::cli::detail {
namespace {

struct ConvertOptions {
  std::string from;
  std::string to;
  bool degrees = false;
};

int run_convert(const ConvertOptions& options, const CommandContext& context) {
  auto from = parse_rotation_format(options.from);
  if (!from) {
    context.err << "kinema rot convert: --from: " << from.error().message << '\n';
    return kExitUsage;
  }
  auto to = parse_rotation_format(options.to);
  if (!to) {
    context.err << "kinema rot convert: --to: " << to.error().message << '\n';
    return kExitUsage;
  }
  std::string line;
  LineWriter output(context.out);
  std::int64_t line_number = 0;
  while (std::getline(context.in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r\v\f") == std::string::npos) continue;  // blank line
    auto q = parse_rotation(line, from.value(), options.degrees);
    if (!q) {
      output.flush();
      context.err << "line " << line_number << ": " << q.error().message << '\n';
      return kExitUsage;
    }
    output.line(format_rotation(q.value(), to.value(), options.degrees));
  }
  return kExitOk;
}

struct InterpolateOptions {
  std::string from;
  std::string to;
  int steps = 10;
  std::string method = "slerp";
};

int run_interpolate(const InterpolateOptions& options, const CommandContext& context) {
  const RotationFormat quat_format{};
  auto q0 = parse_rotation(options.from, quat_format, false);
  if (!q0) {
    context.err << "kinema rot interpolate: --from: " << q0.error().message << '\n';
    return kExitUsage;
  }
  auto q1 = parse_rotation(options.to, quat_format, false);
  if (!q1) {
    context.err << "kinema rot interpolate: --to: " << q1.error().message << '\n';
    return kExitUsage;
  }
  if (options.steps < 1) {
    context.err << "kinema rot interpolate: --steps must be at least 1, got " << options.steps
                << '\n';
    return kExitUsage;
  }
  enum class Method { kSlerp, kNlerp, kEuler } method = Method::kSlerp;
  math::EulerConvention convention{};
  if (options.method == "slerp") {
    method = Method::kSlerp;
  } else if (options.method == "nlerp") {
    method = Method::kNlerp;
  } else if (options.method.starts_with("euler:")) {
    auto c = math::parse_euler_convention(std::string_view(options.method).substr(6));
    if (!c) {
      context.err << "kinema rot interpolate: --method: " << c.error().message << '\n';
      return kExitUsage;
    }
    method = Method::kEuler;
    convention = c.value();
  } else {
    context.err << "kinema rot interpolate: --method: unknown method '" << options.method
                << "'; use slerp, nlerp or euler:SEQ\n";
    return kExitUsage;
  }
  // Euler interpolation: linear in the angles, with the end angles chosen nearest the start so the
  // path does not wind the long way round by 2π.
  const math::Vec3 e0 = math::euler_from_quat(q0.value(), convention).angles;
  const math::Vec3 e1 =
      math::closest_euler(math::euler_from_quat(q1.value(), convention).angles, convention, e0);
  std::string output;
  for (int i = 0; i <= options.steps; ++i) {
    const double t = static_cast<double>(i) / options.steps;
    math::Quat q;
    switch (method) {
      case Method::kSlerp:
        q = math::slerp(q0.value(), q1.value(), t);
        break;
      case Method::kNlerp:
        q = math::nlerp(q0.value(), q1.value(), t);
        break;
      case Method::kEuler:
        q = math::quat_from_euler((1.0 - t) * e0 + t * e1, convention);
        break;
    }
    output += format_rotation(q, quat_format, false);
    output.push_back('\n');
  }
  context.out << output;
  return kExitOk;
}

}  // namespace

void add_rot_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action) {
  CLI::App* rot = app.add_subcommand("rot", "Orientations: convert and interpolate rotations");
  rot->require_subcommand(1);

  auto convert = std::make_shared<ConvertOptions>();
  CLI::App* c = rot->add_subcommand(
      "convert",
      "Convert rotations read one per line from stdin (whitespace-separated numbers) to another "
      "form, one per line on stdout with 17 significant digits. Forms: quat (w x y z), matrix "
      "(9 numbers, row-major), axis-angle (x y z angle), rotvec (x y z), euler:SEQ (scipy naming: "
      "euler:zyx fixed axes, euler:ZYX moving axes). Output quaternions have w >= 0; blank lines "
      "are skipped; a malformed line stops with 'line N: <reason>' and exit status 2.");
  c->add_option("--from", convert->from, "Input form")->required();
  c->add_option("--to", convert->to, "Output form")->required();
  c->add_flag("--degrees", convert->degrees, "Angles in degrees (default radians)");
  c->callback([convert, context, &action] {
    action = [convert, context] { return run_convert(*convert, context); };
  });

  auto interpolate = std::make_shared<InterpolateOptions>();
  CLI::App* i = rot->add_subcommand(
      "interpolate",
      "Print steps+1 unit quaternions (w x y z, w >= 0) from --from to --to at t = k/steps.");
  i->add_option("--from", interpolate->from, "Start quaternion \"w x y z\"")->required();
  i->add_option("--to", interpolate->to, "End quaternion \"w x y z\"")->required();
  i->add_option("--steps", interpolate->steps, "Number of intervals N (prints N+1 rotations)")
      ->required();
  i->add_option("--method", interpolate->method,
                "slerp (shortest arc, constant speed), nlerp, or euler:SEQ (linear in the Euler "
                "angles of SEQ; the lecture's counter-example)")
      ->default_str("slerp");
  i->callback([interpolate, context, &action] {
    action = [interpolate, context] { return run_interpolate(*interpolate, context); };
  });
}

}  // namespace kinema::cli::detail
