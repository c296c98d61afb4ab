#!/usr/bin/python3
"""Writes what Debian's urdfdom reads from every URDF that io.urdfdom_oracle holds kinema to.

Usage: urdfdom_tree.py SOURCE_DIR SHARED_DATA OUT_DIR [URDFDOM_MODEL]. The files: every *.urdf
under SHARED_DATA/robots_urdf (when it exists) and SOURCE_DIR/tests/data/urdf. For each one,
`check_urdf` (liburdfdom-tools) gives whether urdfdom accepts it, its first error line, and the
link tree it prints (root, then each link's parent link, from the indentation); URDFDOM_MODEL
(tests/oracle/urdfdom_model.cpp, built where liburdfdom-dev is installed) adds the joints: type,
parent and child links, origin, axis, limits and <mimic>, and the links' masses. Written to
OUT_DIR/urdfdom_tree.json as {"model_tool": bool, "files": {key: {...}}}, keys "shared/<path under
SHARED_DATA>" and "tests/data/urdf/<name>". Exit 77 (skip) without check_urdf.
"""
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys

source, shared, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
model_tool = sys.argv[4] if len(sys.argv) > 4 and sys.argv[4] else None
check_urdf = shutil.which("check_urdf")
if check_urdf is None:
    print("urdfdom oracle skipped: check_urdf is not installed (Debian's liburdfdom-tools)", file=sys.stderr)
    sys.exit(77)

files = {}
if (shared / "robots_urdf").is_dir():
    for path in sorted((shared / "robots_urdf").rglob("*.urdf")):
        files["shared/" + str(path.relative_to(shared))] = path
else:
    print("urdfdom oracle: ../shared/data is absent; synthetic files only", file=sys.stderr)
for path in sorted((source / "tests" / "data" / "urdf").glob("*.urdf")):
    files["tests/data/urdf/" + path.name] = path
if not files:
    print("urdfdom oracle: no URDF files found", file=sys.stderr)
    sys.exit(1)


def read_check_urdf(path):
    """check_urdf's verdict and link tree: {"accepted", "error", "root", "parents", "crashed"}."""
    run = subprocess.run([check_urdf, str(path)], capture_output=True, text=True, errors="replace")
    result = {"accepted": run.returncode == 0, "crashed": run.returncode < 0 or run.returncode > 128}
    errors = [line.strip() for line in (run.stdout + run.stderr).splitlines() if line.strip().startswith("Error:")]
    result["error"] = re.sub(r"\s+", " ", errors[0]) if errors else ""
    if not result["accepted"]:
        return result
    parents, stack = {}, []
    for line in run.stdout.splitlines():
        root = re.match(r"root Link: (\S*) has", line)
        child = re.match(r"^( *)child\(\d+\):\s+(\S+)", line)
        if root:
            result["root"] = root.group(1)
            stack = [root.group(1)]
        elif child:
            depth = len(child.group(1)) // 4  # four spaces per level below the root
            del stack[depth:]
            parents[child.group(2)] = stack[-1]
            stack.append(child.group(2))
    result["parents"] = parents
    return result


report = {"model_tool": model_tool is not None, "files": {}}
for key, path in files.items():
    entry = {"check_urdf": read_check_urdf(path)}
    if model_tool is not None:
        run = subprocess.run([model_tool, str(path)], capture_output=True, text=True, errors="replace")
        if run.returncode < 0:  # urdfdom itself crashed (it does on some cyclic files)
            entry["model"] = {"accepted": False, "crashed": True}
        elif run.returncode != 0:
            print(f"urdfdom oracle: {model_tool} failed on {path}: {run.stderr.strip()}", file=sys.stderr)
            sys.exit(1)
        else:
            entry["model"] = json.loads(run.stdout)
    report["files"][key] = entry
    verdict = "accepted" if entry["check_urdf"]["accepted"] else "refused: " + entry["check_urdf"]["error"][:90]
    print(f"{key}: {verdict}")
os.makedirs(out, exist_ok=True)
with open(out / "urdfdom_tree.json", "w") as f:
    json.dump(report, f, indent=1)
print(f"{len(files)} URDF files; urdfdom_model {'used' if model_tool else 'not built (liburdfdom-dev absent)'}")
