#!/usr/bin/python3
"""Where a gfdmix cavity vortex is too weak or too strong: the mean error of the swirl against a MAC solution, by band of height.

The centre lines give one number per line; this compares every fluid particle's velocity with the
MAC solution (tools/mac_cavity.py --save, bilinear interpolation) and averages the error of its
component along the clockwise tangent about the primary vortex's centre, t = (y - yc, -(x - xc)) / r.
Negative means the particles turn slower than the reference. Averaged over the bands y > 0.8
(under the lid), 0.2 < y < 0.8 and y < 0.2, with the reference's own mean swirl for scale.

    tools/mac_swirl.py output/mac/uni_re100_n160.npz --re 100 output/graded/re100_L0 output/graded/re100_dx0025
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import cavity_centerlines  # noqa: E402
import mac_cavity  # noqa: E402
import xdmf_reader  # noqa: E402

BANDS = (("y > 0.8", 0.8, 1.0), ("0.2 < y < 0.8", 0.2, 0.8), ("y < 0.2", 0.0, 0.2))


def tangents(points, centre):
    """Clockwise unit tangents about centre (the lid drives the primary vortex clockwise)."""
    r = points - np.asarray(centre)
    t = np.stack([r[:, 1], -r[:, 0]], axis=1)
    return t / np.maximum(np.linalg.norm(t, axis=1), 1e-12)[:, None]


def swirl_errors(points, velocity, reference, centre):
    """[(band, mean swirl error, mean reference swirl, count)] for velocities against reference."""
    t = tangents(points, centre)
    err, ref = ((velocity - reference) * t).sum(axis=1), (reference * t).sum(axis=1)
    out = []
    for name, lo, hi in BANDS:
        m = (points[:, 1] > lo) & (points[:, 1] <= hi)
        out.append((name, float(err[m].mean()), float(ref[m].mean()), int(m.sum())))
    return out


def fluid_state(output_dir):
    xmf = Path(output_dir) / "gfdmix.xmf"
    snap = xdmf_reader.load_snapshot(xmf, xdmf_reader.last_entry(xdmf_reader.read_series(xmf)))
    kind = np.asarray(snap.attributes["kind"]).ravel()
    fluid = kind == cavity_centerlines.KINDS_USED[0]
    vel = np.asarray(snap.attributes["velocity"]).reshape(len(kind), -1)[fluid, :2]
    return snap.position[fluid, :2], vel, snap.time


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("mac", type=Path, help="MAC solution (tools/mac_cavity.py --save)")
    p.add_argument("runs", nargs="+", type=Path, help="gfdmix output folders (the last snapshot of each)")
    p.add_argument("--re", type=int, default=100, choices=(100, 1000))
    p.add_argument("--lid", default="uniform", choices=("uniform", "regularised"))
    p.add_argument("--centre", type=float, nargs=2, default=(0.53, 0.565), help="vortex centre (default: Ghia's at Re = 100)")
    a = p.parse_args(argv)
    n = int(np.load(a.mac)["u"].shape[1])
    mac = mac_cavity.MacCavity(n, a.re, a.lid)
    mac.load(a.mac)
    print(f"mean swirl error against MAC N = {n} about {tuple(a.centre)} (negative: too weak)")
    for run in a.runs:
        x, u, t = fluid_state(run)
        cells = "; ".join(f"{b}: {e:+.4f} (ref {r:.3f}, {c})" for b, e, r, c in swirl_errors(x, u, mac.at(x), a.centre))
        print(f"  {run} (t = {t:g}): {cells}")


if __name__ == "__main__":
    main()
