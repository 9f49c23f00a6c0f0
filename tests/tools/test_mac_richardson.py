#!/usr/bin/python3
"""Self-test of tools/mac_richardson.py, no solver run needed.

Two MAC grids (N = 40 and 80, regularised lid) are filled with a known smooth field plus an error
c h^2 g that vanishes at the walls, saved and read back as tools/mac_cavity.py does. At Ghia's
points each grid is off by about c h^2; the extrapolation (4 m_80 - m_40) / 3 must recover the
field to the interpolation error (O(h^4)), which is what the script's scores rest on.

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
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
