#!/usr/bin/env bash
# The main job on bundled data: installs what is missing, builds Release, runs `kinema demo`, then
# the keyframe commands on the bundled CMU walk (examples/clips/, see PROVENANCE.md there) and a
# path (examples/paths/), the articulated figure, inverse kinematics and the triangulation of a real
# multi-camera take (examples/capture/, Pose2Sim, BSD-3), and a simulated 8-camera capture of the
# CMU walk solved end to end to a moving skeleton (mocap simulate + solve), and a real plug-in-gait
# C3D walk (examples/capture/btk_pig/, BTKData, BSD-3) fitted with the CMU figure (fit ik).
# Usage: scripts/demo.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
# Only what building and running kinema needs: no test oracle or benchmark peer (scripts/test.sh
# installs those).
"$root/scripts/install-deps.sh"
jobs="$(nproc 2>/dev/null || echo 2)"
cmake --preset release -DKINEMA_BUILD_TESTS=OFF -DKINEMA_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build --preset release -j "$jobs" --target kinema >/dev/null
kinema="$root/build/release/apps/kinema/kinema"
"$kinema" demo
walk="$root/examples/clips/cmu_131_01_walk.json"
echo
echo "9. The CMU walk 131_01 (2 s at 120 Hz): key reduction to 0.1° / 1.7 mm, then one sampled frame"
"$kinema" anim reduce "$walk" --tolerance 0.0017 -o "$root/build/release/cmu_131_01_walk_reduced.json"
"$kinema" anim sample "$root/build/release/cmu_131_01_walk_reduced.json" --times 1.0
echo
echo "10. The lecture's two-circle path: Frenet frames flip where the curvature reverses (flags)"
"$kinema" path frames "$root/examples/paths/two_circles.json" --samples 5
echo
echo "11. Paths over two hills (examples/meshes/hills.obj) from (0.2, 1.5) to (2.8, 1.5): total lengths"
for method in plane valley geodesic; do
  "$kinema" path surface "$root/examples/meshes/hills.obj" --from 0.2,1.5,0 --to 2.8,1.5,0 --method "$method" | tail -n 1
done
echo
echo "12. A CMU walk as an articulated figure (examples/motions/cmu_walk.bvh): summary, the left toe's"
echo "    world position at three frames, and export to binary glTF in metres at 30 fps"
"$kinema" bvh info "$root/examples/motions/cmu_walk.bvh" | head -n 2
"$kinema" bvh fk "$root/examples/motions/cmu_walk.bvh" --frames 0,139,277 --joints LeftToeBase_End
"$kinema" convert "$root/examples/motions/cmu_walk.bvh" -o "$root/build/release/cmu_walk.glb" --scale 0.056444 --fps 30
echo
echo "13. Inverse kinematics: the lecture's two-link arm (both solutions; an unreachable target's closest"
echo "    pose), then the CMU figure's left hand reaching up and forward to (14, 24, -33) from frame 0"
"$kinema" ik two-link --l1 1 --l2 0.5 --target 1,0.8
"$kinema" ik two-link --l1 1 --l2 0.5 --target 3,4
"$kinema" ik solve --skeleton "$root/examples/motions/cmu_walk.bvh" --root LeftArm --effector LeftHand \
  --target 14,24,-33 -o "$root/build/release/cmu_reach.bvh" | cut -c1-110
echo "    (solved pose written to build/release/cmu_reach.bvh)"
echo
echo "14. Optical capture: Pose2Sim's balancing trial (examples/capture/pose2sim_balancing: 4 cameras,"
echo "    30 frames of OpenPose keypoints, BSD-3) triangulated with its settings into OpenSim's TRC"
"$kinema" mocap triangulate --cameras "$root/examples/capture/pose2sim_balancing/Calib_qualisys.toml" \
  --observations "$root/examples/capture/pose2sim_balancing/pose-associated" --fps 60 --min-confidence 0.3 \
  --max-reprojection 15 --y-up -o "$root/build/release/pose2sim_balancing.trc" | cut -c1-230
echo "    (21 markers written to build/release/pose2sim_balancing.trc)"
echo
echo "15. The virtual capture studio, end to end: the CMU walk (examples/motions/cmu_walk.bvh, frames 1-120;
    frame 0 is the file's T-pose) filmed"
echo "    by 8 cameras (1280x1024, 120 Hz) with the 43-marker full-body set, rendered images; then the"
echo "    take reconstructed: wand + L-frame calibration, detection, matching, triangulation, tracking,"
echo "    labelling from the marker set, gap filling, the subject calibrated and the skeleton fitted"
take="$root/build/release/studio_take"
recon="$root/build/release/studio_reconstruction"
rm -rf "$take" "$recon"
"$kinema" mocap simulate --motion "$root/examples/motions/cmu_walk.bvh" --rig ring:8 --markers full --frames 1:121 \
  --images -o "$take" >"$root/build/release/studio_simulate.json"
"$kinema" mocap solve "$take" --skeleton "$root/examples/motions/cmu_walk.bvh" -o "$recon" \
  >"$root/build/release/studio_report.json"
"$(command -pv python3)" - "$root/build/release/studio_simulate.json" "$root/build/release/studio_report.json" <<'PY'
import json, sys
sim = json.load(open(sys.argv[1]))
rep = json.load(open(sys.argv[2]))
m, d, c = rep["markers_3d"], rep["detection"], rep["calibration"]
worst = max(cam["position_error_mm"] for cam in rep["cameras"])
print(f"    filmed {sim['frames']} frames x {sim['cameras']} cameras, {sim['markers']} markers: "
      f"{sim['views']['visible']} views visible, {sim['views']['occluded']} hidden by the body; {sim['images']} images")
print(f"    calibration: {c['rms_px']:.3f} px RMS over {c['frames_used']} wand frames, cameras within {worst:.1f} mm of the truth")
print(f"    detection: recall {100 * d['recall']:.2f} %, precision {100 * d['precision']:.2f} %, "
      f"centroid error {d['centroid_error_px']['mean']:.3f} px, {d['detect_us_per_image']:.0f} us an image")
print(f"    3-D markers: error {m['error_mm']['mean']:.2f} mm mean, {m['error_mm']['p95']:.2f} mm p95; "
      f"{100 * m['completeness']:.2f} % of the markers seen by 2+ cameras reconstructed; {m['ghosts']} ghosts")
t = rep.get("tracking")
if t:
    print(f"    tracking: {t['named']} of {sim['markers']} markers named from the marker set (no template), "
          f"{100 * t['label_accuracy']:.1f} % of the samples under their true name, "
          f"{t['gaps_filled']} of {t['gaps']} gaps filled, {t['seconds']:.1f} s")
else:
    print(f"    tracking: not run ({rep.get('tracking_error', 'no marker set')})")
k = rep.get("skeleton")
if k:
    print(f"    skeleton (calibrated on the first second, marker IK with the floor): joints "
          f"{k['mpjpe_mm']['mean']:.1f} mm from the truth on average ({k['joints']} role joints), "
          f"bones {k['bone_length_error_mm']['mean']:.1f} mm, bone directions "
          f"{k['joint_angle_error_deg']['mean']:.1f} deg, feet at most "
          f"{k['floor_penetration_mm']['max']:.2f} mm under the floor")
PY
echo "    take (ground truth, images, calibration takes, scene.glb with the figure and the cameras):"
echo "      build/release/studio_take/   solved (skeleton.bvh, cameras.json, markers.trc named and filled, points.trc, report.json):"
echo "      build/release/studio_reconstruction/"
echo "  A real plug-in-gait walk (BTKData, Vicon C3D) fitted with the CMU figure:"
"$kinema" fit ik --model "$root/examples/motions/cmu_walk.bvh" --marker-set plug-in-gait \
  --trial "$root/examples/capture/btk_pig/PiG_Motion3_FF.c3d" -o "$root/build/release/pig_walk.bvh" | sed 's/^/    /'
echo "      build/release/pig_walk.bvh"
