#!/usr/bin/python3
"""Writes DART's link transforms at full double precision for io.dart_oracle.

Usage: dart_fk.py SHARED_DATA OUT_DIR. For each robot of
robots_urdf/reference/dart-6.12.1_forward_kinematics.dev.json it loads the URDF with Debian's
python3-dartpy (DartLoader, fixed root joint, visual and collision geometry removed as the shared
reference did), sets each listed configuration and writes every link's world transform, in
row-major 4x4 with all 17 digits, to OUT_DIR/dart_fk.json. The shared file prints only 10
decimals; this one lets the test hold kinema to 1e-12. Exit 77 (skip) without dartpy or the data.
"""
import json
import os
import sys
import xml.etree.ElementTree as ET

try:
    import dartpy as dart
    import numpy as np
except ImportError as e:
    print(f"dart oracle skipped: {e}", file=sys.stderr)
    sys.exit(77)

data, out = sys.argv[1], sys.argv[2]
reference = os.path.join(data, "robots_urdf", "reference", "dart-6.12.1_forward_kinematics.dev.json")
if not os.path.exists(reference):
    print("dart oracle skipped: ../shared/data is absent", file=sys.stderr)
    sys.exit(77)
with open(reference) as f:
    robots = json.load(f)["robots"]

loader = dart.utils.DartLoader()
options = loader.getOptions()
options.mDefaultRootJointType = dart.utils.DartLoader.RootJointType.FIXED
loader.setOptions(options)

result = {}
for file, robot in robots.items():
    path = os.path.join(data, "robots_urdf", "example-robot-data", file)
    root = ET.parse(path).getroot()
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                link.remove(element)
    skeleton = loader.parseSkeletonString(ET.tostring(root, encoding="unicode"), dart.common.Uri("file://" + path))
    if skeleton is None:
        print(f"dart oracle: DART could not load {file}", file=sys.stderr)
        sys.exit(1)
    names = [skeleton.getDof(i).getName() for i in range(skeleton.getNumDofs())]
    configs = []
    for config in robot["configs"]:
        q = dict(zip(robot["dof_names"], config["q"]))
        skeleton.setPositions(np.array([q[n] for n in names]))
        links = {}
        for b in range(skeleton.getNumBodyNodes()):
            body = skeleton.getBodyNode(b)
            links[body.getName()] = body.getWorldTransform().matrix().tolist()
        configs.append({"q": q, "T_world_link": links})
    result[file] = {"root_link": skeleton.getRootBodyNode().getName(), "configs": configs}
os.makedirs(out, exist_ok=True)
with open(os.path.join(out, "dart_fk.json"), "w") as f:
    json.dump(result, f)
print(f"dart oracle: {sum(len(r['configs']) for r in result.values())} configurations of {len(result)} robots")
