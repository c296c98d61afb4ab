"""Blender 3.4 reference for kinema's F-curves (curve.blender_fcurve_oracle).

Run: blender -b --factory-startup --python tests/oracle/blender_fcurve.py -- OUT_DIR
Writes OUT_DIR/blender_fcurve.json: seeded random F-curves in both of Blender's auto-handle
smoothing modes — 300 with auto_smoothing 'NONE' (2–8 keys) and 300 with 'CONT_ACCEL' (2–12 keys,
Blender's default for new curves; auto and auto-clamped handles weighted up so that long runs form,
vector, free and aligned keys cutting them) — with every interpolation, handle type and
extrapolation mode; free and aligned handles of random length, some longer than their segment; a
third repeat with the Cycles modifier. Each curve as given to Blender, the handles Blender computed,
and fcurve.evaluate() at 1000 times per curve from before the first to after the last key. Times
are frames (kinema treats them as seconds; the model is unit-free). Exits 77 (ctest skip) when not
run inside Blender.
"""
import json
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from blender_common import f32, output_dir, require_blender  # noqa: E402

interpolations = ["BEZIER"] * 8 + ["CONSTANT", "LINEAR", "SINE", "QUAD", "CUBIC", "QUART", "QUINT",
                                   "EXPO", "CIRC", "BACK", "BOUNCE", "ELASTIC"]
handle_types = ["FREE", "ALIGNED", "VECTOR", "AUTO", "AUTO_CLAMPED", "AUTO_CLAMPED", "AUTO"]
# Smoothing acts on runs of auto keys: mostly auto, the other types cutting the runs.
smooth_handle_types = ["AUTO"] * 4 + ["AUTO_CLAMPED"] * 4 + ["VECTOR", "FREE", "ALIGNED"]


def random_curve(rng, index, smoothing, max_keys, types):
    """One random F-curve made in Blender: its keys as given, Blender's handles and samples."""
    n = rng.randint(2, max_keys)
    times = [rng.uniform(-30, 30)]
    for _ in range(n - 1):
        times.append(times[-1] + rng.choice([1.0, rng.uniform(0.5, 20)]))
    values = [rng.choice([rng.uniform(-10, 10), 0.0, 1.0]) for _ in range(n)]
    fc = action.fcurves.new("location" if smoothing == "NONE" else "scale", index=index)
    fc.auto_smoothing = smoothing
    fc.extrapolation = rng.choice(["CONSTANT", "LINEAR"])
    for t, v in zip(times, values):
        fc.keyframe_points.insert(t, v)
    given = []
    same_type = rng.random() < 0.5  # many curves use one handle type throughout, as animators do
    common = rng.choice(types)
    for i, k in enumerate(fc.keyframe_points):
        k.select_control_point = k.select_left_handle = k.select_right_handle = False
        k.interpolation = rng.choice(interpolations)
        k.easing = rng.choice(["AUTO", "EASE_IN", "EASE_OUT", "EASE_IN_OUT"])
        k.back = rng.uniform(0, 3)
        k.amplitude = rng.uniform(0, 6)
        k.period = rng.uniform(0.5, 10)
        k.handle_left_type = common if same_type else rng.choice(types)
        k.handle_right_type = common if same_type else rng.choice(types)
        gap_l = (k.co[0] - fc.keyframe_points[i - 1].co[0]) if i > 0 else 5.0
        gap_r = (fc.keyframe_points[i + 1].co[0] - k.co[0]) if i + 1 < n else 5.0
        k.handle_left = (k.co[0] - rng.uniform(0.05, 1.3) * gap_l, k.co[1] + rng.uniform(-5, 5))
        k.handle_right = (k.co[0] + rng.uniform(0.05, 1.3) * gap_r, k.co[1] + rng.uniform(-5, 5))
        given.append({
            "t": k.co[0], "v": k.co[1], "interpolation": k.interpolation.lower(), "easing": k.easing.lower(),
            "back": k.back, "amplitude": k.amplitude, "period": k.period,
            "left_type": k.handle_left_type.lower(), "right_type": k.handle_right_type.lower(),
            "left": list(k.handle_left), "right": list(k.handle_right),
        })
    extrapolation = fc.extrapolation.lower()
    if rng.random() < 0.35:  # repeat with Blender's Cycles modifier (extend stays constant)
        fc.extrapolation = "CONSTANT"
        cycles = fc.modifiers.new("CYCLES")
        mode = rng.choice(["REPEAT", "REPEAT_OFFSET"])
        cycles.mode_before = cycles.mode_after = mode
        extrapolation = "cyclic" if mode == "REPEAT" else "cyclic_offset"
    fc.update()
    for g, k in zip(given, fc.keyframe_points):
        g["blender_left"] = list(k.handle_left)
        g["blender_right"] = list(k.handle_right)
    t_first, t_last = fc.keyframe_points[0].co[0], fc.keyframe_points[-1].co[0]
    key_times = [k.co[0] for k in fc.keyframe_points]
    samples = []
    period = t_last - t_first
    margin = 2.5 * period if extrapolation.startswith("cyclic") else 10.0
    shifts = [m * period for m in range(-4, 5)] if extrapolation.startswith("cyclic") else [0.0]
    for i in range(1100):  # ≥ 1000 remain after the snapping band is skipped
        t = f32(t_first - margin + (period + 2 * margin) * i / 1099.0)
        # Blender snaps to a key within 1e-4 frames (after the cycle mapping); kinema does not.
        # Keep clear of that band.
        if any(0 < abs(t - kt - sh) < 2e-4 + 1e-6 * abs(t) for kt in key_times for sh in shifts):
            continue
        samples.append([t, fc.evaluate(t)])
    for kt in key_times:
        samples.append([kt, fc.evaluate(kt)])
    return {"extrapolation": extrapolation,
            "auto_smoothing": "none" if smoothing == "NONE" else "continuous_acceleration",
            "keys": given, "samples": samples}


bpy = require_blender("blender fcurve oracle")
out_dir = output_dir()
action = bpy.data.actions.new("kinema_fcurve_oracle")
rng = random.Random(20261214)  # the 'NONE' set is the one of earlier versions of this script
curves = [random_curve(rng, index, "NONE", 8, handle_types) for index in range(300)]
rng = random.Random(20261218)
curves += [random_curve(rng, index, "CONT_ACCEL", 12, smooth_handle_types) for index in range(300)]
with open(os.path.join(out_dir, "blender_fcurve.json"), "w") as f:
    json.dump({"blender": bpy.app.version_string, "curves": curves}, f)
print(f"wrote {len(curves)} F-curves from Blender {bpy.app.version_string}")
