#!/usr/bin/python3
"""Writes scipy.signal / scipy.interpolate reference data for mocap_track_filter.scipy_oracle.

Usage: scipy_filter.py OUT_DIR. Writes OUT_DIR/scipy_filter.json:
  butterworth: [{order, cutoff, rate, b, a, x, y}]  y = filtfilt(*butter(order, cutoff, fs=rate), x)
               over several orders, cut-offs, rates and signal lengths, the shortest one sample
               longer than filtfilt's default padlen (3 * max(len(a), len(b))), and for each
               filter a signal of exactly padlen samples (`rejected`: scipy raises there).
  spline:      [{x, y, lam, values}]  make_smoothing_spline(x, y, lam=lam)(x) for given lam
  gcv:         [{x, y, lam, values}]  make_smoothing_spline(x, y) (lam from GCV) on unit-spaced
               abscissae, where scipy's search bound (0, n) does not cut the minimum off.
Floats are written with repr (round-trip exact). Exit 77 (skip) without scipy >= 1.10.
"""
import json
import os
import sys

try:
    import numpy as np
    import scipy
    from scipy import signal
    from scipy.interpolate import make_smoothing_spline
except ImportError as e:  # a user's machine without the oracle
    print(f"scipy oracle skipped: {e}", file=sys.stderr)
    sys.exit(77)

out = sys.argv[1]
os.makedirs(out, exist_ok=True)
rng = np.random.default_rng(20261223)


def marker_like(n, rate, scale):
    """A marker coordinate: slow sinusoids, a drift, and measurement noise."""
    t = np.arange(n) / rate
    x = scale * (0.3 * np.sin(2 * np.pi * 1.1 * t + rng.uniform(0, 6)) +
                 0.05 * np.sin(2 * np.pi * 4.7 * t + rng.uniform(0, 6)) + 0.2 * t + 0.5)
    return x + rng.normal(0.0, 0.002 * scale, n)


butterworth = []
for order, cutoff, rate in [(1, 6.0, 60.0), (2, 6.0, 60.0), (2, 10.0, 100.0), (2, 12.0, 120.0),
                            (3, 8.0, 60.0), (4, 6.0, 60.0), (4, 20.0, 200.0), (2, 25.0, 60.0),
                            (6, 10.0, 100.0), (8, 15.0, 120.0), (2, 4.0, 250.0)]:
    b, a = signal.butter(order, cutoff, fs=rate)
    padlen = 3 * max(len(a), len(b))
    for n, scale in [(padlen + 1, 1000.0), (padlen + 2, 1.0), (50, 1.0), (500, 1000.0),
                     (2000, 1.0)]:
        if n <= padlen:
            continue
        x = marker_like(n, rate, scale)
        y = signal.filtfilt(b, a, x)
        butterworth.append({"order": order, "cutoff": cutoff, "rate": rate, "b": b.tolist(),
                            "a": a.tolist(), "x": x.tolist(), "y": y.tolist()})
    x = marker_like(padlen, rate, 1.0)
    try:
        signal.filtfilt(b, a, x)
        raise SystemExit("scipy filtfilt accepted a signal of padlen samples")
    except ValueError:
        butterworth.append({"order": order, "cutoff": cutoff, "rate": rate, "b": b.tolist(),
                            "a": a.tolist(), "x": x.tolist(), "rejected": True})

spline = []
for n, lam, spacing in [(5, 0.5, 1.0), (12, 3.0, 1.0), (40, 0.01, 0.5), (200, 1e-6, 1 / 60),
                        (300, 100.0, 1.0), (100, 0.0, 1.0)]:
    x = np.cumsum(rng.uniform(0.5, 1.5, n)) * spacing
    y = np.sin(x / (spacing * 7.0)) + rng.normal(0, 0.05, n)
    values = make_smoothing_spline(x, y, lam=lam)(x)
    spline.append({"x": x.tolist(), "y": y.tolist(), "lam": lam, "values": values.tolist()})

gcv = []
for n, noise in [(60, 0.05), (150, 0.02), (400, 0.1)]:
    x = np.arange(n, dtype=float)
    y = np.sin(x / 9.0) + 0.3 * np.cos(x / 23.0) + rng.normal(0, noise, n)
    spl = make_smoothing_spline(x, y)
    # The λ scipy found (the spline's coefficients give it back only implicitly: refit on a grid
    # and keep the λ whose fit matches scipy's).
    values = spl(x)
    lams = np.logspace(-3, np.log10(n), 700)  # steps of about 2 %
    errs = [np.max(np.abs(make_smoothing_spline(x, y, lam=l)(x) - values)) for l in lams]
    lam = float(lams[int(np.argmin(errs))])
    if lam >= 0.99 * n:
        continue  # scipy's bound cut the minimum off
    gcv.append({"x": x.tolist(), "y": y.tolist(), "lam": lam, "values": values.tolist()})

with open(os.path.join(out, "scipy_filter.json"), "w") as f:
    json.dump({"scipy": scipy.__version__, "butterworth": butterworth, "spline": spline,
               "gcv": gcv}, f)
print(f"wrote scipy {scipy.__version__} filter reference ({len(butterworth)} filtfilt, "
      f"{len(spline)} spline, {len(gcv)} GCV cases) to {out}")
