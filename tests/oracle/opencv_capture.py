#!/usr/bin/python3
"""Writes OpenCV reference data for mocap.opencv_oracle.

Usage: opencv_capture.py OUT_DIR. Writes OUT_DIR/opencv_capture.json with, from seeded synthetic
scenes (numpy's default_rng):
  projection:    a Brown-Conrady camera (K, k1 k2 p1 p2 k3, rvec, tvec), 300 world points and
                 cv2.projectPoints' pixels;
  calibration:   12 views of a 9 x 6 board (25 mm) by another camera, pixels with 0.2 px noise,
                 and cv2.calibrateCamera's RMS, K and distortion (default flags);
  triangulation: two pinhole projection matrices, 200 points, noisy pixels (0.3 px) and
                 cv2.triangulatePoints' points (dehomogenised).
Exit 77 (skip) without OpenCV or numpy.
"""
import json
import os
import sys

try:
    import cv2
    import numpy as np
except ImportError as e:  # a user's machine without the oracle
    print(f"OpenCV oracle skipped: {e}", file=sys.stderr)
    sys.exit(77)

out = sys.argv[1]
os.makedirs(out, exist_ok=True)
rng = np.random.default_rng(20261217)
doc = {"tool": f"OpenCV {cv2.__version__} (python3-opencv)"}

# Projection.
K = np.array([[1210.5, 0.0, 655.25], [0.0, 1204.75, 498.5], [0.0, 0.0, 1.0]])
dist = np.array([-0.21, 0.09, 8e-4, -5e-4, -0.02])
rvec = np.array([0.3, -0.8, 0.15])
tvec = np.array([0.2, -0.1, 3.5])
X = rng.uniform([-1.2, -1.0, -0.8], [1.2, 1.0, 0.8], size=(300, 3))
uv, _ = cv2.projectPoints(X, rvec, tvec, K, dist)
doc["projection"] = {"K": K.tolist(), "dist": dist.tolist(), "rvec": rvec.tolist(), "tvec": tvec.tolist(),
                     "points": X.tolist(), "pixels": uv.reshape(-1, 2).tolist()}

# Planar calibration.
Kc = np.array([[830.0, 0.0, 322.0], [0.0, 828.0, 243.0], [0.0, 0.0, 1.0]])
dc = np.array([-0.25, 0.08, 1e-3, -6e-4, 0.0])
board = np.array([[0.025 * (i % 9), 0.025 * (i // 9), 0.0] for i in range(54)])
views = []
obj_pts, img_pts = [], []
while len(views) < 12:
    r = rng.uniform(-0.5, 0.5, 3)
    t = np.array([rng.uniform(-0.15, 0.0), rng.uniform(-0.12, 0.0), rng.uniform(0.35, 0.6)])
    p, _ = cv2.projectPoints(board, r, t, Kc, dc)
    p = p.reshape(-1, 2)
    if (p < 5).any() or (p[:, 0] > 634).any() or (p[:, 1] > 474).any():
        continue
    p = p + rng.normal(0.0, 0.2, p.shape)
    views.append(p.tolist())
    obj_pts.append(board.astype(np.float32))
    img_pts.append(p.astype(np.float32).reshape(-1, 1, 2))
rms, K_out, d_out, _, _ = cv2.calibrateCamera(obj_pts, img_pts, (640, 480), None, None)
doc["calibration"] = {"width": 640, "height": 480, "board": board.tolist(),
                      "views": [np.asarray(v, dtype=np.float32).astype(float).tolist() for v in views],
                      "rms": rms, "K": K_out.tolist(), "dist": d_out.reshape(-1).tolist()}

# Triangulation (two views, no distortion).
K1 = np.array([[1000.0, 0.0, 640.0], [0.0, 1000.0, 512.0], [0.0, 0.0, 1.0]])
R1, _ = cv2.Rodrigues(np.array([0.0, 0.35, 0.0]))
R2, _ = cv2.Rodrigues(np.array([0.05, -0.4, 0.02]))
t1 = np.array([[-0.8], [0.0], [4.0]])
t2 = np.array([[0.9], [0.1], [4.1]])
P1 = K1 @ np.hstack([R1, t1])
P2 = K1 @ np.hstack([R2, t2])
Xt = rng.uniform([-0.8, -0.8, -0.8], [0.8, 0.8, 0.8], size=(200, 3))
def proj(P, X):
    h = (P @ np.hstack([X, np.ones((len(X), 1))]).T).T
    return h[:, :2] / h[:, 2:]
x1 = proj(P1, Xt) + rng.normal(0.0, 0.3, (200, 2))
x2 = proj(P2, Xt) + rng.normal(0.0, 0.3, (200, 2))
H = cv2.triangulatePoints(P1, P2, x1.T.copy(), x2.T.copy())
Xo = (H[:3] / H[3]).T
doc["triangulation"] = {"K": K1.tolist(), "rvec1": [0.0, 0.35, 0.0], "t1": t1.ravel().tolist(),
                        "rvec2": [0.05, -0.4, 0.02], "t2": t2.ravel().tolist(), "truth": Xt.tolist(),
                        "pixels1": x1.tolist(), "pixels2": x2.tolist(), "opencv": Xo.tolist()}

with open(os.path.join(out, "opencv_capture.json"), "w") as f:
    json.dump(doc, f)
print(f"wrote {os.path.join(out, 'opencv_capture.json')}")
