// `kinema anim sample` and `kinema anim reduce`.
#include <fmt/format.h>

#include <memory>
#include <ostream>

#include <CLI/CLI.hpp>

#include "command_support.hpp"
#include "rot_commands.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/curve/bake.hpp"
#include "kinema/curve/key_reduction.hpp"
#include "kinema/io/clip_json.hpp"

namespace kinema::cli::detail {
namespace {

struct SampleOptions {
  std::string clip;
  std::string times;
  double rate = 0.0;
  double from = 0.0;
  double to = std::numeric_limits<double>::quiet_NaN();
};

int run_sample(const SampleOptions& options, const CommandContext& context) {
  const auto clip = io::read_clip_json(options.clip);
  if (!clip) {
    context.err << "kinema anim sample: " << clip.error().to_string() << '\n';
    return kExitUsage;
  }
  core::Result<std::vector<double>> times = std::vector<double>{};
  if (!options.times.empty()) {
    times = parse_number_list(options.times);
    if (!times)
      return fail(context, "kinema anim sample: ",
                  fmt::format("--times: {} of seconds", times.error().message));
  } else {
    times = curve::bake_times({.rate = options.rate, .from = options.from, .to = options.to},
                              clip->duration(), clip->frame_rate());
  }
  if (!times) {
    context.err << "kinema anim sample: " << times.error().message << '\n';
    return kExitUsage;
  }
  std::vector<double> values(clip->layout().size());
  curve::ClipScratch scratch = curve::make_clip_scratch(*clip);
  LineWriter output(context.out);
  for (double t : *times) {
    clip->evaluate(t, values, scratch);
    output.line(io::format_sample(*clip, t, values));
  }
  return kExitOk;
}

struct ReduceCommandOptions {
  std::string clip;
  std::string output;
  double tolerance = 0.0;
  double angular_tolerance = 0.0;
  double sample_rate = 0.0;
  bool report = false;
};

int run_reduce(const ReduceCommandOptions& options, const CommandContext& context) {
  const auto clip = io::read_clip_json(options.clip);
  if (!clip) {
    context.err << "kinema anim reduce: " << clip.error().to_string() << '\n';
    return kExitUsage;
  }
  const auto result = curve::reduce_keys(*clip, {.tolerance = options.tolerance,
                                                 .angular_tolerance = options.angular_tolerance,
                                                 .sample_rate = options.sample_rate});
  if (!result) {
    context.err << "kinema anim reduce: " << result.error().message << '\n';
    return kExitUsage;
  }
  if (auto written = io::write_clip_json(options.output, result->clip.desc()); !written) {
    context.err << "kinema anim reduce: " << written.error().to_string() << '\n';
    return kExitUsage;
  }
  std::size_t before = 0, after = 0;
  for (const curve::TrackReduction& t : result->tracks) {
    before += t.keys_before;
    after += t.keys_after;
    if (options.report) {
      context.out << fmt::format("{}: {} keys -> {}, max error {:.3g}\n", t.target, t.keys_before,
                                 t.keys_after, t.max_error);
    }
  }
  context.out << fmt::format("{} tracks: {} keys -> {} (ratio {:.2f}); wrote {}\n",
                             result->tracks.size(), before, after, result->ratio(), options.output);
  return kExitOk;
}

}  // namespace

void add_anim_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action) {
  CLI::App* anim = app.add_subcommand(
      "anim", "Keyframe animation clips: sample and reduce (docs/clip-format.md)");
  anim->require_subcommand(1);

  auto sample = std::make_shared<SampleOptions>();
  CLI::App* s = anim->add_subcommand(
      "sample",
      "Evaluate a clip file at given times and print one JSON object per line: "
      "{\"t\": <seconds>, \"values\": {\"<track name>\": <number or array>, ...}} "
      "(quaternions as [w,x,y,z], transforms as [tx,ty,tz,w,x,y,z], points as [[x,y,z],...]).");
  s->add_option("clip", sample->clip, "Clip JSON file")->required();
  auto* times =
      s->add_option("--times", sample->times, "Comma-separated times in seconds, e.g. 0,0.5,1");
  auto* rate =
      s->add_option("--rate", sample->rate, "Sample at this rate (Hz) from --from to --to");
  times->excludes(rate);
  s->add_option("--from", sample->from, "First time (s) with --rate")
      ->default_str("0")
      ->needs(rate);
  s->add_option("--to", sample->to, "Last time (s) with --rate")
      ->default_str("the clip's duration")
      ->needs(rate);
  s->callback([sample, context, &action] {
    action = [sample, context] {
      if (sample->times.empty() && !(sample->rate > 0.0)) {
        context.err << "kinema anim sample: give --times T1,T2,... or --rate HZ (positive)\n";
        return kExitUsage;
      }
      return run_sample(*sample, context);
    };
  });

  auto reduce = std::make_shared<ReduceCommandOptions>();
  CLI::App* r = anim->add_subcommand(
      "reduce",
      "Write a clip with the fewest keys that stay within --tolerance of the input's dense samples "
      "(every key and the clip's frame grid): Bézier keys for values, rotation-spline keys for "
      "rotations and normals (angles in radians). The output is written atomically.");
  r->add_option("clip", reduce->clip, "Clip JSON file")->required();
  r->add_option("--tolerance", reduce->tolerance,
                "Largest error, in the values' units (and radians for rotations)")
      ->required();
  r->add_option("-o,--output", reduce->output, "Output clip JSON file")->required();
  r->add_option("--angular-tolerance", reduce->angular_tolerance,
                "Largest rotation error (radians); default --tolerance");
  r->add_option("--sample-rate", reduce->sample_rate,
                "Dense sample rate (Hz); default the clip's frame rate");
  r->add_flag("--report", reduce->report, "Print one line per track");
  r->callback([reduce, context, &action] {
    action = [reduce, context] { return run_reduce(*reduce, context); };
  });
}

}  // namespace kinema::cli::detail
