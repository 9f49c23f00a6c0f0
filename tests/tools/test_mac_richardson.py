#!/usr/bin/python3
"""Self-test of tools/mac_richardson.py, no solver run needed.

Two MAC grids (N = 40 and 80, regularised lid) are filled with a known smooth field plus an error
c h^2 g that vanishes at the walls, saved and read back as tools/mac_cavity.py does. At Ghia's
points each grid is off by about c h^2; the extrapolation (4 m_80 - m_40) / 3 must recover the
field to the interpolation error (O(h^4)), which is what the script's scores rest on.

The time-step sequence (--dt_sequence) is checked on errors e(dt) = S + a dt^p with known S, a and
p per point: the observed order and the limit must come back to round-off, and points where the
order is not defined must get the first-order limit and be flagged.

Run: /usr/bin/python3 tests/tools/test_mac_richardson.py   (exit status 1 if any check fails)
"""
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.dont_write_bytecode = True
sys.path.insert(0, str(ROOT / "tools"))
import cavity_centerlines  # noqa: E402
import mac_cavity  # noqa: E402
import mac_richardson  # noqa: E402


def fu(y):  # u on x = 0.5: 0 at the bottom, the lid speed 16 (1/2)^2 (1/2)^2 = 1 at the top
    return y ** 3 + 0.3 * np.sin(np.pi * y)


def fv(x):
    return x * np.sin(np.pi * x)


def synthetic(n, c, folder):
    s = mac_cavity.MacCavity(n, 1000, "regularised")
    h = 1.0 / n
    centres = (np.arange(n) + 0.5) * h
    s.u[n // 2] = fu(centres) + c * h ** 2 * np.sin(np.pi * centres)
    s.v[:, n // 2] = fv(centres) + c * h ** 2 * np.sin(2 * np.pi * centres)
    path = Path(folder) / f"n{n}.npz"
    s.save(path, 60.0, 1e-3)
    return mac_richardson.load_mac(path, 1000, "regularised")


def main():
    ghia = cavity_centerlines.load_references(1000)["ghia1982"]
    points = {k: np.asarray(ghia[k][0]) for k in ("u", "v")}
    exact = {"u": fu(points["u"]), "v": fv(points["v"])}
    with tempfile.TemporaryDirectory() as folder:
        coarse, fine = synthetic(40, 5.0, folder), synthetic(80, 5.0, folder)
        mc, _, ref = mac_richardson.extrapolate(coarse, fine, points)
    failed = False
    for k in ("u", "v"):
        grid_error = np.abs(mc[k] - exact[k]).max()
        limit_error = np.abs(ref[k] - exact[k]).max()
        ok = grid_error > 1e-3 and limit_error < 2e-5
        failed |= not ok
        print(f"{k}: N = 40 off by {grid_error:.2e}, extrapolation off by {limit_error:.2e} {'ok' if ok else 'FAILED'}")
    return 1 if (failed or not check_dt_sequence()) else 0


def check_dt_sequence():
    spatial = np.array([0.6, -1.1, 2.0, -0.3, 0.8])
    amplitude = np.array([-15.0, 20.0, 8.0, -4.0, 3.0])
    order = np.array([1.0, 1.6, 2.0, 0.8, 3.0])
    e = [spatial + amplitude * dt ** order for dt in (0.2, 0.1, 0.05)]
    p, limit, observed = mac_richardson.time_limit(*e)
    ok = observed.all() and np.abs(p - order).max() < 1e-12 and np.abs(limit - spatial).max() < 1e-12
    print(f"dt sequence: order off by {np.abs(p - order).max():.1e}, limit off by {np.abs(limit - spatial).max():.1e} {'ok' if ok else 'FAILED'}")
    # differences of opposite sign (d1 = -1, d2 = +0.5) and a point whose order is below the range
    e1, e2, e3 = np.array([1.0, 1.0]), np.array([2.0, 0.5]), np.array([1.5, 0.5 - 0.5 / 2 ** 0.2])
    p, limit, observed = mac_richardson.time_limit(e1, e2, e3)
    first_order = 2 * e3 - e2
    flagged = not observed.any() and np.isnan(p[0]) and abs(p[1] - 0.2) < 1e-12
    flagged &= np.abs(limit - first_order).max() < 1e-15
    print(f"dt sequence, undefined and out-of-range orders fall back to first order: {'ok' if flagged else 'FAILED'}")
    return ok and flagged


if __name__ == "__main__":
    sys.exit(main())
