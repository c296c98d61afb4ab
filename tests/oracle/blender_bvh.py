# Imports BVH files with Blender's own BVH importer (run inside Debian's Blender 3.4:
# blender -b --factory-startup --python-exit-code 1 --python blender_bvh.py -- DIR) and checks every
# joint's world position at the sampled frames against kinema's forward kinematics
# (DIR/bvh_fk.json, written by io.write_bvh_reference) within 1e-6 of the figure's height.
import builtins
import json
import os
import sys

import bpy

# Debian's Blender 3.4 BVH importer opens files with mode "rU", which Debian's Python 3.11 no longer
# accepts ("U" had meant universal newlines, now the default): drop the "U".
_open = builtins.open


def _open_without_u(file, mode="r", *args, **kwargs):
    return _open(file, mode.replace("U", ""), *args, **kwargs)


builtins.open = _open_without_u

directory = sys.argv[sys.argv.index("--") + 1]
with open(os.path.join(directory, "bvh_fk.json")) as f:
    ref = json.load(f)

failed = False
for entry in ref["files"]:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_anim.bvh(filepath=entry["bvh"], global_scale=1.0, frame_start=1, use_fps_scale=False,
                            rotate_mode="NATIVE", axis_forward="-Z", axis_up="Y")
    armature = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
    worst, worst_at, checked = 0.0, "", 0
    for frame, joints in entry["positions"].items():
        bpy.context.scene.frame_set(1 + int(frame))
        bpy.context.view_layer.update()
        for name, expected in joints.items():
            bone = armature.pose.bones.get(name)
            if bone is None:
                print(f"blender_bvh: {entry['bvh']}: no bone called {name}")
                failed = True
                continue
            head = armature.matrix_world @ bone.head
            # The importer turns BVH's Y-up into Blender's Z-up: BVH (x, y, z) = Blender (x, z, -y).
            bvh = (head.x, head.z, -head.y)
            error = max(abs(bvh[i] - expected[i]) for i in range(3)) / entry["height"]
            checked += 1
            if error > worst:
                worst, worst_at = error, f"{name} at frame {frame}"
    print(f"blender_bvh: {os.path.basename(entry['bvh'])}: {checked} joint positions, worst relative error "
          f"{worst:.3g} ({worst_at})")
    if worst > 1e-6 or checked == 0:
        failed = True
sys.exit(1 if failed else 0)
