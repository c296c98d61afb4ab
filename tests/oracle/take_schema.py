"""Oracle for the take directory's files: each JSON Schema in docs/ (take, rig, observations,
lframe, joints, visibility, report), checked by python3-jsonschema (Debian), must accept the files
kinema wrote into a take directory and a reconstruction directory, and reject each of them with
one required field removed (so that a schema that accepts anything fails here). Run with the
system interpreter: /usr/bin/python3 take_schema.py SOURCE_DIR TAKE_DIR RECONSTRUCTION_DIR."""
import copy
import json
import pathlib
import sys

try:
    import jsonschema
except ImportError:
    print("python3-jsonschema is not installed: skipping the schema oracle")
    sys.exit(77)

source, take, out = (pathlib.Path(a) for a in sys.argv[1:4])
# File (relative to its directory) → schema, and the required field removed for the negative case.
files = [
    (take, "take.json", "take", "wand"),
    (take, "cameras.json", "rig", "cameras"),
    (take, "calibration/cameras.json", "rig", "cameras"),
    (take, "blobs.json", "observations", "frames"),
    (take, "projections.json", "observations", "cameras"),
    (take, "calibration/wand.json", "observations", "frames"),
    (take, "calibration/lframe_observations.json", "observations", "frames"),
    (take, "calibration/lframe.json", "lframe", "observations"),
    (take, "joints.json", "joints", "joints"),
    (take, "visibility.json", "visibility", "markers"),
    (out, "cameras.json", "rig", "cameras"),
    (out, "detections.json", "observations", "cameras"),
    (out, "report.json", "report", "calibration"),
]
validators = {}
failures = []
for directory, name, schema_name, required in files:
    if schema_name not in validators:
        schema = json.loads((source / "docs" / f"{schema_name}.schema.json").read_text())
        jsonschema.Draft202012Validator.check_schema(schema)
        validators[schema_name] = jsonschema.Draft202012Validator(schema)
    validator = validators[schema_name]
    path = directory / name
    if not path.is_file():
        failures.append(f"{path}: missing")
        continue
    document = json.loads(path.read_text())
    errors = list(validator.iter_errors(document))
    if errors:
        failures.append(f"{path}: {schema_name}.schema.json rejects it: {errors[0].message[:200]}")
    broken = copy.deepcopy(document)
    del broken[required]
    if validator.is_valid(broken):
        failures.append(f"{path} without \"{required}\": {schema_name}.schema.json accepts it")
    print(f"{path.relative_to(directory.parent)}: {'valid' if not errors else 'invalid'} "
          f"({schema_name}.schema.json)")
# Deeper refusals: a visibility code that is no code, a point with a negative confidence, a
# report whose ghost rate is negative.
visibility = json.loads((take / "visibility.json").read_text())
visibility["frames"][0][visibility["cameras"][0]] = "q"
if validators["visibility"].is_valid(visibility):
    failures.append("visibility.schema.json accepts the code 'q'")
blobs = json.loads((take / "blobs.json").read_text())
camera = next(c for c in blobs["frames"][0])
blobs["frames"][0][camera][0] = [1.0, 2.0, -1.0]
if validators["observations"].is_valid(blobs):
    failures.append("observations.schema.json accepts a negative confidence")
report = json.loads((out / "report.json").read_text())
if "markers_3d" in report:
    report["markers_3d"]["ghost_rate"] = -1
    if validators["report"].is_valid(report):
        failures.append("report.schema.json accepts a negative ghost rate")
if failures:
    print("\n".join(failures))
    sys.exit(1)
print("the schemas agree with every file kinema wrote")
