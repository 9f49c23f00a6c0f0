#!/usr/bin/python3
"""Self-test of tools/mac_swirl.py, no solver run needed.

Particles on a jittered lattice get the velocity of a reference field plus c(y) times the clockwise
unit tangent about the vortex centre, with c = -0.01 under the lid, +0.02 in the middle band and
0.005 at the bottom, and an extra radial component that must not count. The tool's band means must
return those c, and the reference swirl of a solid-body rotation w r must be w times the mean radius.

Run: /usr/bin/python3 tests/tools/test_mac_swirl.py   (exit status 1 if any check fails)
"""
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.dont_write_bytecode = True
sys.path.insert(0, str(ROOT / "tools"))
import mac_swirl  # noqa: E402


def main():
    rng = np.random.default_rng(7)
    g = (np.arange(40) + 0.5) / 40
    x = np.array([(a, b) for b in g for a in g]) + rng.uniform(-0.005, 0.005, (1600, 2))
    centre = (0.53, 0.565)
    t = mac_swirl.tangents(x, centre)
    r = x - np.asarray(centre)
    w = 2.0
    reference = w * np.linalg.norm(r, axis=1)[:, None] * t  # solid-body rotation, clockwise
    c = np.where(x[:, 1] > 0.8, -0.01, np.where(x[:, 1] > 0.2, 0.02, 0.005))
    velocity = reference + c[:, None] * t + 0.3 * r  # the radial part is not swirl
    failed = 0
    for (name, lo, hi), (band, err, ref, count) in zip(mac_swirl.BANDS, mac_swirl.swirl_errors(x, velocity, reference, centre)):
        m = (x[:, 1] > lo) & (x[:, 1] <= hi)
        want_err, want_ref = float(c[m][0]), float(w * np.linalg.norm(r[m], axis=1).mean())
        ok = band == name and abs(err - want_err) < 1e-12 and abs(ref - want_ref) < 1e-12 and count == int(m.sum())
        print(f"{band}: error {err:+.6f} (want {want_err:+.6f}), reference {ref:.6f} (want {want_ref:.6f}), {count} particles: {'ok' if ok else 'FAIL'}")
        failed += not ok
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
