// Keyframe animation end to end: read a clip file, layer an additive "shake" on one target, bake
// the stack to 60 Hz, reduce the baked keys back to a few Bézier keys, and write the result.
// Claims checked: the reduced clip stays within its tolerance of the bake at every frame, and has
// far fewer keys.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "kinema/curve/bake.hpp"
#include "kinema/curve/key_reduction.hpp"
#include "kinema/io/clip_json.hpp"

int main(int argc, char** argv) {
  using namespace kinema;
  const std::filesystem::path out_dir = argc > 1 ? argv[1] : ".";
  const auto ball = io::read_clip_json(KINEMA_EXAMPLE_CLIP);
  if (!ball) {
    std::fprintf(stderr, "%s\n", ball.error().to_string().c_str());
    return 1;
  }
  // An additive layer: the ball's height shakes by ±2 cm at 5 Hz, fading in over half a second.
  curve::ClipDesc shake;
  curve::TrackDesc wobble{.name = "ball.height", .extrapolation = curve::Extrapolation::kCyclic};
  for (double t : {0.0, 0.1, 0.2}) {
    curve::TrackKey k;
    k.time = t;
    k.value = {t == 0.1 ? 0.02 : -0.02};
    wobble.keys.push_back(k);
  }
  shake.tracks.push_back(wobble);
  const auto stack = curve::LayerStack::build(
      {{.clip = std::make_shared<const curve::Clip>(*ball)},
       {.clip = std::make_shared<const curve::Clip>(curve::Clip::build(shake).value()),
        .mode = curve::BlendMode::kAdd,
        .blend_in = 0.5}});
  if (!stack) return 1;
  const curve::Clip baked = curve::bake(*stack, {.rate = 60.0}).value();
  const double tolerance = 1e-3;  // 1 mm, and 1 mrad for rotations
  const curve::ReduceResult reduced = curve::reduce_keys(baked, {.tolerance = tolerance}).value();
  int failures = 0;
  std::printf("%-22s %8s %8s %12s\n", "target", "baked", "reduced", "max error");
  for (const curve::TrackReduction& t : reduced.tracks) {
    std::printf("%-22s %8zu %8zu %12.2e\n", t.target.c_str(), t.keys_before, t.keys_after,
                t.max_error);
    failures += t.max_error <= tolerance * (1 + 1e-9) ? 0 : 1;
  }
  std::printf("ratio %.1f : 1\n", reduced.ratio());
  failures += reduced.ratio() > 3.0 ? 0 : 1;
  const auto written =
      io::write_clip_json(out_dir / "layered_ball_reduced.json", reduced.clip.desc());
  if (!written) {
    std::fprintf(stderr, "%s\n", written.error().to_string().c_str());
    return 1;
  }
  std::printf("wrote %s\n", (out_dir / "layered_ball_reduced.json").c_str());
  return failures == 0 ? 0 : 1;
}
