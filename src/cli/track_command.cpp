// `kinema mocap track`: unlabelled marker points (TRC or C3D) → trajectories, optionally named
// from a labelled template frame; a JSON summary on stdout.
#include <fmt/format.h>

#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command_support.hpp"
#include "marker_file.hpp"
#include "mocap_commands.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/mocap/track/label.hpp"
#include "kinema/mocap/track/label_template.hpp"
#include "kinema/mocap/track/marker_set_labelling.hpp"
#include "kinema/mocap/track/track.hpp"

namespace kinema::cli::detail {
namespace {

constexpr std::string_view kWho = "kinema mocap track: ";

struct TrackCommandOptions {
  std::string input;
  std::string output;
  std::string template_file;
  std::optional<std::size_t> template_frame;
  std::string marker_set;
  std::size_t max_gap = mocap::TrackOptions{}.max_gap;
};

int run_track(const TrackCommandOptions& o, const CommandContext& context) {
  if (lower_extension(o.output) != ".trc")
    return fail(context, kWho, fmt::format("the output is a .trc file, not '{}'", o.output));
  if (o.template_frame && o.template_file.empty())
    return fail(context, kWho, "--template-frame needs --template");
  auto input = read_marker_file(o.input, kWho, context);
  if (!input) return fail(context, kWho, input.error());
  if (!o.marker_set.empty() && !o.template_file.empty())
    return fail(context, kWho, "--marker-set and --template exclude each other: give one");
  std::optional<mocap::MarkerSetModel> model;
  if (!o.marker_set.empty()) {
    // No template: the set's body model (the generic humanoid) fitted to the take's best frames.
    auto set = marker_set_of(o.marker_set);
    if (!set) return fail(context, kWho, "--marker-set: " + set.error().message);
    auto made = mocap::make_marker_set_model(*set);
    if (!made) return fail(context, kWho, "--marker-set: " + made.error().message);
    model = std::move(*made);
  }
  std::optional<mocap::LabelTemplate> label_template;
  if (!o.template_file.empty()) {
    auto labelled = read_marker_file(o.template_file, kWho, context);
    if (!labelled) return fail(context, kWho, labelled.error());
    auto t = mocap::template_from_frame(labelled->trajectories(), o.template_frame);
    if (!t) return fail(context, kWho, fmt::format("{}: {}", o.template_file, t.error().message));
    label_template = std::move(*t);
  }
  // With a template or a marker set the labeller judges every fragment too (min_trajectory = 1);
  // those no name takes are left out below min_length samples (ghost flicker). The take is
  // tracked once: label_take's vote runs over the same trajectories.
  mocap::TrackOptions track_options{.max_gap = o.max_gap};
  if (label_template || model) track_options.min_trajectory = 1;
  auto tracked = mocap::track_markers(input->trajectories(), track_options);
  if (!tracked) return fail(context, kWho, tracked.error());
  if (model) {
    auto seed = mocap::label_take(*model, input->trajectories(), tracked->trajectories);
    if (!seed) return fail(context, kWho, seed.error());
    label_template = std::move(seed->labelling.labels);
  }
  mocap::MarkerTrajectories out = std::move(tracked->trajectories);
  std::size_t labelled_count = 0;
  std::size_t swaps = tracked->swaps_repaired;
  std::size_t unlabelled = tracked->unlabelled_points;
  if (label_template) {
    auto named = mocap::label_markers(out, *label_template,
                                      {.min_unnamed = mocap::TrackOptions{}.min_length});
    if (!named) return fail(context, kWho, named.error());
    labelled_count = named->labelled;
    swaps += named->swaps_repaired;
    unlabelled = tracked->unlabelled_points + named->unlabelled_points;
    out = std::move(named->trajectories);
  }
  io::TrcData trc = io::trc_of(std::move(out), o.input);
  if (io::trc_unit_scale(input->units()) > 0.0) trc.units = input->units();
  if (auto written = io::write_trc(o.output, trc); !written)
    return fail(context, kWho, written.error());
  nlohmann::ordered_json summary;
  summary["frames"] = tracked->frames;
  summary["trajectories"] = trc.trajectories.markers.size();
  summary["labelled"] = labelled_count;
  summary["swaps_repaired"] = swaps;
  summary["unlabelled_points"] = unlabelled;
  context.out << summary.dump() << '\n';
  return kExitOk;
}

}  // namespace

void add_track_command(CLI::App& mocap, const CommandContext& context,
                       std::function<int()>& action) {
  auto o = std::make_shared<TrackCommandOptions>();
  CLI::App* t = mocap.add_subcommand(
      "track",
      "Link unlabelled marker points (each frame's points of a .trc or .c3d file, columns without "
      "identity) into trajectories T1…Tk, ghosts left out; with --template, name them after a "
      "labelled frame of the same subject (the template's names in its order, then T1… for the "
      "rest). Gaps stay empty. Prints a JSON summary {frames, trajectories, labelled, "
      "swaps_repaired, unlabelled_points} (docs/mocap.md, \"Tracking and labelling\")");
  t->add_option("input", o->input, "Points to track: .trc or .c3d")->required();
  t->add_option("-o,--output", o->output, "Output TRC file (the input's unit; written atomically)")
      ->required();
  t->add_option("--template", o->template_file,
                "Labelled .trc or .c3d of the same subject (a static trial or any labelled take)");
  t->add_option("--template-frame", o->template_frame,
                "0-based frame of the template file to match (default: the first frame where all "
                "its markers are seen)");
  t->add_option("--marker-set", o->marker_set,
                "Without a template: name the trajectories with this marker set (a built-in name: "
                "minimal, full, plug-in-gait, or a marker-set JSON file), its body model fitted "
                "to the take's best frames");
  t->add_option("--max-gap", o->max_gap,
                "Occlusion timeout in frames: a marker unseen longer is not resumed")
      ->default_val(mocap::TrackOptions{}.max_gap)
      ->check(CLI::PositiveNumber);
  t->callback([o, context, &action] { action = [o, context] { return run_track(*o, context); }; });
}

}  // namespace kinema::cli::detail
