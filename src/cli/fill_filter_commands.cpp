// `kinema mocap fill` and `kinema mocap filter`: gap filling and filtering of marker files (TRC or
// C3D in, TRC or C3D out by the output's extension).
#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <ostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command_support.hpp"
#include "marker_file.hpp"
#include "mocap_commands.hpp"
#include "rot_commands.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/io/c3d.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/mocap/track/fill.hpp"
#include "kinema/mocap/track/filter.hpp"

namespace kinema::cli::detail {
namespace {

using nlohmann::ordered_json;

struct FillCommandOptions {
  std::string input;
  std::string output;
  std::string method = "auto";
  std::size_t max_gap = 0;
  bool extrapolate = false;
};

int run_fill(const FillCommandOptions& o, const CommandContext& context) {
  constexpr std::string_view kWho = "kinema mocap fill: ";
  const auto method = mocap::parse_fill_method(o.method);
  if (!method) return fail(context, kWho, method.error().message);
  auto file = read_marker_file(o.input, kWho, context);
  if (!file) return fail(context, kWho, file.error());
  mocap::MarkerTrajectories& t = file->trajectories();
  const auto report =
      mocap::fill_gaps(t, {.method = *method, .max_gap = o.max_gap, .extrapolate = o.extrapolate});
  if (!report) return fail(context, kWho, report.error());
  if (auto w = write_marker_file(*file, o.input, o.output); !w)
    return fail(context, kWho, w.error());
  ordered_json doc;
  doc["gaps"] = report->gaps.size();
  doc["filled"] = report->filled_count();
  ordered_json by_method = ordered_json::object();
  for (mocap::FillMethod m :
       {mocap::FillMethod::kLinear, mocap::FillMethod::kSpline, mocap::FillMethod::kPattern,
        mocap::FillMethod::kRigid, mocap::FillMethod::kPca})
    by_method[std::string(mocap::to_string(m))] = report->count(m);
  doc["by_method"] = by_method;
  std::size_t blended = 0;  // gaps whose fill mixes two methods' (counted above by the first)
  for (const mocap::GapFill& g : report->gaps)
    blended += g.filled() && g.blended_with != mocap::FillMethod::kNone ? 1U : 0U;
  doc["blended"] = blended;
  ordered_json unfilled = ordered_json::array();
  for (const mocap::GapFill& g : report->gaps) {
    if (g.filled()) continue;
    unfilled.push_back({{"marker", t.markers[g.marker]},
                        {"first", g.gap.frames.first},
                        {"frames", g.gap.frames.size()},
                        {"reason", g.reason}});
  }
  doc["unfilled"] = unfilled;
  context.out << doc.dump() << '\n';
  return kExitOk;
}

struct FilterCommandOptions {
  std::string input;
  std::string output;
  double lowpass_hz = 0.0;
  int order = 2;
  bool gcv = false;
  bool kalman = false;
};

int run_filter(const FilterCommandOptions& o, const CommandContext& context, bool lowpass) {
  constexpr std::string_view kWho = "kinema mocap filter: ";
  const int chosen = (lowpass ? 1 : 0) + (o.gcv ? 1 : 0) + (o.kalman ? 1 : 0);
  if (chosen != 1) return fail(context, kWho, "choose one filter: --lowpass HZ, --gcv or --kalman");
  auto file = read_marker_file(o.input, kWho, context);
  if (!file) return fail(context, kWho, file.error());
  mocap::MarkerTrajectories& t = file->trajectories();
  core::Result<mocap::FilterReport> report = core::invalid_argument("no filter");
  std::string method;
  if (lowpass) {
    method = fmt::format("butterworth order {} at {:g} Hz (zero lag)", o.order, o.lowpass_hz);
    report = mocap::lowpass_filter(t, {.cutoff_hz = o.lowpass_hz, .order = o.order});
  } else if (o.gcv) {
    method = "gcv spline";
    report = mocap::gcv_spline_filter(t);
  } else {
    method = "kalman";
    report = mocap::kalman_filter(t);
  }
  if (!report) return fail(context, kWho, report.error());
  if (auto w = write_marker_file(*file, o.input, o.output); !w)
    return fail(context, kWho, w.error());
  ordered_json doc;
  doc["method"] = method;
  doc["runs"] = report->runs.size();
  doc["filtered"] = report->filtered_count();
  ordered_json skipped = ordered_json::array();
  for (const mocap::FilteredRun& r : report->runs) {
    if (r.filtered) continue;
    skipped.push_back({{"marker", t.markers[r.marker]},
                       {"first", r.frames.first},
                       {"frames", r.frames.size()},
                       {"reason", r.reason}});
  }
  doc["skipped"] = skipped;
  context.out << doc.dump() << '\n';
  return kExitOk;
}

}  // namespace

void add_fill_filter_commands(CLI::App& mocap, const CommandContext& context,
                              std::function<int()>& action) {
  auto fill = std::make_shared<FillCommandOptions>();
  CLI::App* f = mocap.add_subcommand(
      "fill",
      "Fill the gaps of marker trajectories (TRC or C3D in; TRC or C3D out by extension, in the "
      "input's unit); prints a JSON summary {gaps, filled, by_method, blended, unfilled}");
  f->add_option("input", fill->input, "Marker file (.trc or .c3d)")->required();
  f->add_option("-o,--output", fill->output, "Output marker file (.trc or .c3d)")->required();
  f->add_option("--method", fill->method,
                "auto (per gap: up to 0.07 s by spline; longer ones by PCA over the markers seen "
                "through the gap, or rigid, spline, pattern, linear where one of them does "
                "clearly better on the marker's own samples beside the gap), linear, spline, "
                "pattern, rigid or pca")
      ->default_val("auto");
  f->add_option("--max-gap", fill->max_gap, "Longest gap filled, in frames (0: any)")
      ->default_val(0);
  f->add_flag("--extrapolate", fill->extrapolate,
              "Also fill gaps at the start or end of a marker's data (pattern, rigid and pca "
              "only; default: never extrapolate)");
  f->footer(
      "Every method reads only samples that were seen, never another fill; gaps left "
      "unfilled are listed with the reason. See docs/mocap.md, \"Gap filling\".");
  f->callback(
      [fill, context, &action] { action = [fill, context] { return run_fill(*fill, context); }; });

  auto filter = std::make_shared<FilterCommandOptions>();
  CLI::App* g = mocap.add_subcommand(
      "filter",
      "Filter marker trajectories run by run (a filter never bridges a gap): a zero-lag "
      "Butterworth low-pass equal to scipy's filtfilt(butter(N, HZ, fs=rate)), a GCV smoothing "
      "spline or a constant-velocity Kalman smoother; prints a JSON summary {method, runs, "
      "filtered, skipped}");
  g->add_option("input", filter->input, "Marker file (.trc or .c3d)")->required();
  g->add_option("-o,--output", filter->output, "Output marker file (.trc or .c3d)")->required();
  CLI::Option* lowpass =
      g->add_option("--lowpass", filter->lowpass_hz,
                    "Butterworth low-pass cut-off (Hz), below half the frame rate");
  g->add_option("--order", filter->order,
                "scipy's butter order N (filtfilt runs it twice, so 2N in effect)")
      ->default_val(2);
  g->add_flag("--gcv", filter->gcv,
              "Cubic smoothing spline, smoothing chosen per coordinate and run by generalised "
              "cross-validation");
  g->add_flag("--kalman", filter->kalman,
              "Constant-velocity Kalman (RTS) smoother, noise estimated per coordinate and run by "
              "maximum likelihood");
  g->footer(
      "Runs too short for the filter (for --lowpass: not longer than filtfilt's padding of "
      "3 (N + 1) samples) are left as they are and listed. See docs/mocap.md, "
      "\"Filtering\".");
  g->callback([filter, lowpass, context, &action] {
    const bool chosen_lowpass = lowpass->count() > 0;
    action = [filter, chosen_lowpass, context] {
      return run_filter(*filter, context, chosen_lowpass);
    };
  });
}

}  // namespace kinema::cli::detail
