#!/usr/bin/python3
"""Writes scipy.spatial.transform.Rotation reference data for math.scipy_oracle.

Usage: scipy_euler.py OUT_DIR. For each of the 24 conventions (scipy naming) writes
  <name>.angles.f64   N x 3 seeded random angles (radians), plus gimbal-lock neighbourhoods
  <name>.quat.f64     N x 4 scipy from_euler quaternions, as w x y z
  <name>.euler.f64    M x 3 scipy as_euler of the shared random rotations
and quats.f64 (M x 4, w x y z, the shared random rotations). Exit 77 (skip) without scipy.
"""
import os
import sys
import warnings

try:
    import numpy as np
    from scipy.spatial.transform import Rotation
except ImportError as e:  # a user's machine without the oracle
    print(f"scipy oracle skipped: {e}", file=sys.stderr)
    sys.exit(77)

N = 100_000      # random angle triples per convention
M = 20_000       # random rotations for as_euler
NEAR = 2_000     # per singular value: middle angle within 1e-9 of it

out = sys.argv[1]
os.makedirs(out, exist_ok=True)
rng = np.random.default_rng(20261213)
quats = Rotation.random(M, random_state=rng)
np.ascontiguousarray(np.roll(quats.as_quat(), 1, axis=1), dtype="<f8").tofile(os.path.join(out, "quats.f64"))

def seqs():
    for a in "xyz":
        for b in "xyz":
            for c in "xyz":
                if a != b and b != c:
                    yield a + b + c

for low in seqs():
    for name in (low, low.upper()):
        proper = name[0].lower() == name[2].lower()
        lo, hi = (0.0, np.pi) if proper else (-np.pi / 2, np.pi / 2)
        angles = np.column_stack([rng.uniform(-np.pi, np.pi, N), rng.uniform(lo, hi, N),
                                  rng.uniform(-np.pi, np.pi, N)])
        singular = (0.0, np.pi) if proper else (-np.pi / 2, np.pi / 2)
        near = []
        for s in singular:
            block = np.column_stack([rng.uniform(-np.pi, np.pi, NEAR), s + rng.uniform(-1e-9, 1e-9, NEAR),
                                     rng.uniform(-np.pi, np.pi, NEAR)])
            near.append(block)
        angles = np.vstack([angles] + near)
        q = Rotation.from_euler(name, angles).as_quat()
        np.ascontiguousarray(angles, dtype="<f8").tofile(os.path.join(out, f"{name}.angles.f64"))
        np.ascontiguousarray(np.roll(q, 1, axis=1), dtype="<f8").tofile(os.path.join(out, f"{name}.quat.f64"))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # gimbal-lock warnings
            e = quats.as_euler(name)
        np.ascontiguousarray(e, dtype="<f8").tofile(os.path.join(out, f"{name}.euler.f64"))
print(f"wrote scipy {__import__('scipy').__version__} reference for 24 conventions to {out}")
