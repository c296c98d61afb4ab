#include "kinema/mocap/pipeline/simulate_capture.hpp"

#include <fmt/format.h>

#include <utility>

#include "kinema/core/assert.hpp"

namespace kinema::mocap {
namespace {

std::vector<std::string> names_of(const std::vector<Camera>& rig) {
  std::vector<std::string> out;
  for (const Camera& c : rig) out.push_back(c.name);
  return out;
}

// The take's frames, rendered when read.
class RenderedFrames final : public FrameSource {
 public:
  RenderedFrames(Take take, std::vector<std::vector<MarkerSpot>> reflections, double exposure_s,
                 std::uint64_t seed)
      : take_(std::move(take)),
        reflections_(std::move(reflections)),
        cameras_(names_of(take_.cameras)),
        exposure_s_(exposure_s),
        seed_(seed) {}

  const std::vector<std::string>& cameras() const noexcept override { return cameras_; }
  std::size_t frame_count() const noexcept override { return take_.frame_count; }
  core::Result<void> read(std::size_t camera, std::size_t frame,
                          core::Image8& image) const override {
    KINEMA_ASSERT(camera < cameras_.size() && frame < take_.frame_count, "frame out of range");
    RenderOptions render;
    render.reflections = reflections_[camera];
    render_take_frame(take_, frame, camera, exposure_s_, render, seed_, image);
    return core::ok();
  }
  std::string describe(std::size_t camera) const override {
    return fmt::format("<rendered frames of {}>", cameras_[camera]);
  }

 private:
  Take take_;
  std::vector<std::vector<MarkerSpot>> reflections_;
  std::vector<std::string> cameras_;
  double exposure_s_;
  std::uint64_t seed_;
};

// Frames of the empty volume: noise and the reflections. Frame f of camera c is the studio's
// (f · cameras + c)-th empty image, seeded from it.
class EmptyVolumeFrames final : public FrameSource {
 public:
  EmptyVolumeFrames(std::vector<Camera> rig, std::vector<std::vector<MarkerSpot>> reflections,
                    std::size_t frames, std::uint64_t seed)
      : rig_(std::move(rig)),
        reflections_(std::move(reflections)),
        cameras_(names_of(rig_)),
        frames_(frames),
        seed_(seed) {}

  const std::vector<std::string>& cameras() const noexcept override { return cameras_; }
  std::size_t frame_count() const noexcept override { return frames_; }
  core::Result<void> read(std::size_t camera, std::size_t frame,
                          core::Image8& image) const override {
    KINEMA_ASSERT(camera < cameras_.size() && frame < frames_, "frame out of range");
    image = core::Image8(rig_[camera].width, rig_[camera].height);
    RenderOptions render;
    render.reflections = reflections_[camera];
    const std::uint64_t index = frame * rig_.size() + camera;
    render_markers({}, render, seed_ * 7919u + index, image);
    return core::ok();
  }
  std::string describe(std::size_t camera) const override {
    return fmt::format("<empty volume of {}>", cameras_[camera]);
  }

 private:
  std::vector<Camera> rig_;
  std::vector<std::vector<MarkerSpot>> reflections_;
  std::vector<std::string> cameras_;
  std::size_t frames_;
  std::uint64_t seed_;
};

}  // namespace

core::Result<void> CaptureSimulationOptions::validate() const {
  KINEMA_TRY(film.validate());
  KINEMA_TRY(lens.validate());
  if (reflections < 0) return core::invalid_argument("reflections must not be negative");
  if (wand_frames < 50) return core::invalid_argument("wand_frames must be at least 50");
  if (lframe_frames < 1) return core::invalid_argument("lframe_frames must be at least 1");
  return core::ok();
}

core::Result<SimulatedCapture> simulate_capture(const skeleton::Motion& motion,
                                                const skeleton::PlacedMarkerSet& markers,
                                                std::span<const Camera> rig,
                                                const CaptureSimulationOptions& options) {
  KINEMA_TRY(options.validate());
  auto filmed = simulate_take(motion, markers, rig, options.film);
  if (!filmed) return filmed.error();
  SimulatedCapture out;
  out.filmed = std::move(*filmed);
  const Take& take = out.filmed;
  const double fps = 1.0 / take.frame_time;
  const std::uint64_t seed = options.film.seed;
  OnCameraBlobs sent = on_camera_blobs(take, options.reflections, options.film.noise_px, seed);
  out.reflections = std::move(sent.reflections);
  out.exposure_s = options.lens.exposure_s;
  out.seed = seed;

  CaptureTake& capture = out.capture;
  capture.frame_rate = fps;
  capture.blobs = std::move(sent.blobs);
  capture.nominal_rig = nominal_rig(rig, options.lens, options.nominal_focal_from_rig);
  capture.wand = {.a = kWandA_m, .b = kWandB_m};
  WandTake wand = film_wand(rig, kWandA_m, kWandB_m, kWandCentre, kWandHalfExtent,
                            options.wand_frames, options.film.noise_px, seed + 1);
  capture.wand_observations = std::move(wand.observations);
  capture.wand_observations.frame_rate = fps;
  capture.lframe.markers_in_world = default_lframe();
  capture.lframe_observations = film_static(rig, capture.lframe.markers_in_world,
                                            options.lframe_frames, options.film.noise_px, seed + 2);
  capture.lframe_observations.frame_rate = fps;

  GroundTruth& truth = out.truth;
  truth.rig.assign(rig.begin(), rig.end());
  truth.markers = make_trajectories(take.marker_names, take.frame_count, fps);
  truth.markers.positions = take.markers_in_world;
  truth.joints = make_trajectories(take.joint_names, take.frame_count, fps);
  truth.joints.positions = take.joints_in_world;
  truth.projections = visible_projections(take);
  truth.marker_diameter_m = take.marker_diameter_m;
  return out;
}

std::shared_ptr<const FrameSource> rendered_frames(const SimulatedCapture& capture) {
  return std::make_shared<RenderedFrames>(capture.filmed, capture.reflections, capture.exposure_s,
                                          capture.seed);
}

std::shared_ptr<const FrameSource> empty_volume_frames(const SimulatedCapture& capture,
                                                       std::size_t frames) {
  return std::make_shared<EmptyVolumeFrames>(capture.filmed.cameras, capture.reflections, frames,
                                             capture.seed);
}

}  // namespace kinema::mocap
