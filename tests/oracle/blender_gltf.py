# Imports a kinema glTF export with Blender's own glTF importer (run inside Debian's Blender 3.4:
# blender -b --factory-startup --python-exit-code 1 --python blender_gltf.py -- DIR) and checks
# that every joint's world position at the sampled times matches kinema's forward kinematics
# (DIR/walk_fk.json) within 1e-5 of the figure's height. Exit status 1 on a mismatch.
import json
import math
import os
import sys

import bpy
import numpy

# Debian's Blender 3.4 glTF importer still says numpy.bool, which Debian's numpy 1.24 removed (the
# builtin bool is what it always meant).
if not hasattr(numpy, "bool"):
    numpy.bool = bool

directory = sys.argv[sys.argv.index("--") + 1]
with open(os.path.join(directory, "walk_fk.json")) as f:
    ref = json.load(f)

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=os.path.join(directory, ref["file"]))
armature = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
scene = bpy.context.scene
fps = scene.render.fps / scene.render.fps_base
action = armature.animation_data.action
start = action.frame_range[0]

worst = 0.0
worst_at = ""
checked = 0
for sample in ref["samples"]:
    frame = start + sample["time"] * fps
    scene.frame_set(int(math.floor(frame)), subframe=frame - math.floor(frame))
    bpy.context.view_layer.update()
    for name, expected in sample["joints"].items():
        bone = armature.pose.bones.get(name)
        if bone is None:
            print(f"blender_gltf: no bone called {name}")
            sys.exit(1)
        head = armature.matrix_world @ bone.head
        # Blender is Z-up; its importer maps glTF (x, y, z) to Blender (x, -z, y).
        gltf = (head.x, head.z, -head.y)
        error = max(abs(gltf[i] - expected[i]) for i in range(3)) / ref["height"]
        checked += 1
        if error > worst:
            worst, worst_at = error, f"{name} at t = {sample['time']:.4f} s"
print(f"blender_gltf: {checked} joint positions, worst relative error {worst:.3g} ({worst_at})")
sys.exit(0 if worst <= 1e-5 and checked > 0 else 1)
