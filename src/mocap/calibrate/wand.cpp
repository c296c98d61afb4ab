// The wand calibration's driver (calibrate_wand: its input checks, the five steps of
// wand_steps.hpp, the world frame and the reports) and its options.
#include "kinema/mocap/calibrate/wand.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "wand_steps.hpp"

#include "kinema/mocap/triangulate/triangulate.hpp"

namespace kinema::mocap {
namespace {

using math::Vec3;

// The inputs calibrate_wand refuses: too few cameras, a bad wand, a lens it does not estimate,
// a blob of a camera outside the rig. Returns the rig to start from (poses cleared).
core::Result<std::vector<Camera>> starting_rig(std::span<const Camera> initial,
                                               std::span<const ObservationFrame> frames,
                                               const Wand& wand) {
  const std::size_t n_cameras = initial.size();
  if (n_cameras < 2) return core::invalid_argument("wand calibration needs at least 2 cameras");
  if (!(wand.a > 0.0) || !(wand.b > 0.0) || !std::isfinite(wand.a) || !std::isfinite(wand.b))
    return core::invalid_argument("the wand lengths must be positive");
  if (std::abs(wand.a - wand.b) < 0.05 * std::max(wand.a, wand.b))
    return core::invalid_argument(
        "the wand's two spacings must differ by at least 5 % so that its ends can be told apart");
  std::vector<Camera> rig(initial.begin(), initial.end());
  for (Camera& c : rig) {
    c.cam_from_world = {};
    if (!std::holds_alternative<BrownConrady>(c.distortion))
      return core::invalid_argument("wand calibration estimates Brown–Conrady lenses only");
    if (auto v = c.validate(); !v) return v.error();
  }
  for (std::size_t f = 0; f < frames.size(); ++f)
    for (const Observation& o : frames[f])
      if (o.camera < 0 || static_cast<std::size_t>(o.camera) >= n_cameras)
        return core::invalid_argument(fmt::format(
            "frame {} has a blob of camera {}; the rig has {} cameras", f, o.camera, n_cameras));
  return rig;
}

// The reports of the calibrated rig: per-camera and overall RMS of the adjusted wands' markers
// (`rig_from_adjusted` maps the adjustment's world to the rig's; plain squared errors), the
// frames used, and the wand re-measured by triangulating its ends with the rig (nonlinear).
void report_calibration(std::span<const Camera> rig, const detail::WandSightings& seen,
                        const detail::BundleAdjustment& adjustment,
                        const math::RigidTransform& rig_from_adjusted, const Wand& wand,
                        WandCalibration& out) {
  const std::size_t n_cameras = rig.size();
  const double offsets[3] = {0.0, wand.a, wand.a + wand.b};
  double total = 0.0;
  int total_n = 0;
  out.per_camera.resize(n_cameras);
  for (const detail::WandBlock& w : adjustment.wands) {
    const Vec3 a(w.a[0], w.a[1], w.a[2]);
    const Vec3 d(w.d[0], w.d[1], w.d[2]);
    for (std::size_t c = 0; c < n_cameras; ++c) {
      const WandSighting& s = seen[w.row][c];
      if (!s.found) continue;
      for (int m = 0; m < 3; ++m) {
        const Vec3 world = rig_from_adjusted.apply(a + offsets[m] * d);
        const double e2 =
            (project(rig[c], world).pixel - s.abc[static_cast<std::size_t>(m)]).squaredNorm();
        out.per_camera[c].rms_px += e2;
        total += e2;
        ++total_n;
      }
    }
  }
  for (std::size_t c = 0; c < n_cameras; ++c) {
    const int observations = adjustment.observations[c];
    out.per_camera[c].observations = observations;
    out.per_camera[c].frames = adjustment.frames_seen[c];
    out.per_camera[c].rms_px =
        observations > 0 ? std::sqrt(out.per_camera[c].rms_px / observations) : 0.0;
  }
  out.rms_px = total_n > 0 ? std::sqrt(total / total_n) : 0.0;
  out.frames_used = static_cast<int>(adjustment.wands.size());
  double sum = 0.0;
  double sum2 = 0.0;
  int count = 0;
  for (const detail::WandBlock& w : adjustment.wands) {
    Vec3 ends[2];
    bool ok = true;
    for (int e = 0; e < 2 && ok; ++e) {
      std::vector<Observation> obs;
      for (std::size_t k = 0; k < n_cameras; ++k)
        if (seen[w.row][k].found)
          obs.push_back({static_cast<int>(k), seen[w.row][k].abc[e == 0 ? 0 : 2], 1.0});
      const TriangulatedPoint t = triangulate(rig, obs);
      ok = t.status == TriangulationStatus::kOk;
      ends[e] = t.point_in_world;
    }
    if (!ok) continue;
    const double err = (ends[1] - ends[0]).norm() - (wand.a + wand.b);
    sum += err;
    sum2 += err * err;
    ++count;
  }
  if (count > 0) {
    out.wand_length_mean_error_m = sum / count;
    out.wand_length_rms_error_m = std::sqrt(sum2 / count);
  }
}

}  // namespace

core::Result<void> WandOptions::validate() const {
  const auto bad = [](std::string_view field, const std::string& what) {
    return core::invalid_argument(fmt::format("wand options: {} {}", field, what));
  };
  if (!(collinearity_px > 0.0) || !std::isfinite(collinearity_px))
    return bad("collinearity_px",
               fmt::format("{} must be a finite number of pixels > 0", collinearity_px));
  if (!(ratio_tolerance > 0.0) || !std::isfinite(ratio_tolerance))
    return bad("ratio_tolerance", fmt::format("{} must be finite and > 0", ratio_tolerance));
  if (auto r = ransac.validate(); !r) return bad("ransac:", r.error().message);
  if (min_cameras_per_frame < 2)
    return bad("min_cameras_per_frame", fmt::format("{} must be ≥ 2", min_cameras_per_frame));
  if (max_iterations < 1)
    return bad("max_iterations", fmt::format("{} must be ≥ 1", max_iterations));
  return core::ok();
}

core::Result<WandCalibration> calibrate_wand(std::span<const Camera> initial,
                                             std::span<const ObservationFrame> frames,
                                             const Wand& wand, const WandOptions& options,
                                             const LFrame& lframe,
                                             std::span<const ObservationFrame> lframe_frames) {
  auto start = starting_rig(initial, frames, wand);
  if (!start) return start.error();
  KINEMA_TRY(options.validate());
  std::vector<Camera> rig = std::move(*start);

  // 1. The wand in every view.
  auto seen = detail::find_wand_in_frames(rig, frames, wand, options);
  if (!seen) return seen.error();
  // 2. The best-connected pair from the essential matrix.
  auto pair = detail::initialise_pair(rig, *seen, wand, options);
  if (!pair) return pair.error();
  // 3. The other cameras by resection against triangulated wand markers.
  KINEMA_TRY(detail::add_cameras_by_resection(rig, *seen, *pair));
  // 4. Bundle adjustment over cameras and wands, the pair's first camera the gauge.
  auto adjustment = detail::bundle_adjust(rig, *seen, wand, options, pair->first);
  if (!adjustment) return adjustment.error();
  // World = the first camera's frame (rig order).
  const math::RigidTransform old_from_new = rig[0].cam_from_world.inverse();
  for (Camera& c : rig) c.cam_from_world = c.cam_from_world * old_from_new;
  WandCalibration out;
  report_calibration(rig, *seen, *adjustment, old_from_new.inverse(), wand, out);
  // 5. The L-frame.
  if (!lframe.markers_in_world.empty()) {
    auto aligned = align_to_lframe(rig, lframe, lframe_frames);
    if (!aligned) return aligned.error();
    out.lframe_applied = true;
    out.lframe_rms_m = aligned->rms_m;
  }
  out.cameras = std::move(rig);
  out.iterations = adjustment->iterations;
  out.converged = adjustment->converged;
  return out;
}

}  // namespace kinema::mocap
