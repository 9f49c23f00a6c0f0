#!/usr/bin/python3
"""Particle-scale content of a fixed-particle (-eulerian) velocity field on the uniform lattice.

For every interior lattice node the velocity minus the mean of its four lattice neighbours; the
rms of that residual over the rms of the velocity. A smooth field gives about (pi dx)^2 / 2 (3e-3 for
sin(pi x) sin(pi y) at dx = 0.025); a mode that alternates from particle to particle gives 2. Used to
compare projections (docs/cavity_results.md, "An orthogonal projection on fixed particles").

    /usr/bin/python3 tools/lattice_noise.py --dx 0.025 [--time T] output/orth/re1000_d025 [more dirs]
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.dont_write_bytecode = True
sys.path.insert(0, str(Path(__file__).resolve().parent))
import xdmf_reader  # noqa: E402


def lattice_field(position, velocity, dx):
    """Velocities (n x n x 2) at the nodes (i + 1/2) dx, from particles on that lattice."""
    n = int(round(1.0 / dx))
    ij = np.floor(position[:, :2] / dx).astype(int)
    if ij.min() < 0 or ij.max() >= n or len({tuple(k) for k in ij}) != len(ij) or len(ij) != n * n:
        raise ValueError(f"the fluid particles do not fill the {n} x {n} lattice of spacing {dx}")
    field = np.zeros((n, n, 2))
    field[ij[:, 0], ij[:, 1]] = velocity[:, :2]
    return field


def particle_scale_ratio(field):
    """rms(u - mean of the 4 neighbours) over interior nodes / rms(u) over all nodes."""
    inner = field[1:-1, 1:-1] - 0.25 * (field[2:, 1:-1] + field[:-2, 1:-1] + field[1:-1, 2:] + field[1:-1, :-2])
    return float(np.sqrt((inner**2).mean() / (field**2).mean()))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", type=float, required=True, help="lattice spacing of the run")
    ap.add_argument("--time", type=float, help="snapshot time (nearest; default: last)")
    ap.add_argument("dirs", nargs="+", help="output folders holding gfdmix.xmf")
    args = ap.parse_args()
    for d in args.dirs:
        xmf = Path(d) / "gfdmix.xmf"
        entries = xdmf_reader.read_series(xmf)
        entry = xdmf_reader.entry_at(entries, args.time) if args.time is not None else xdmf_reader.last_entry(entries)
        snap = xdmf_reader.load_snapshot(xmf, entry)
        fluid = np.asarray(snap.attributes["kind"]).ravel() == 0
        field = lattice_field(np.asarray(snap.position)[fluid], np.asarray(snap.attributes["velocity"])[fluid], args.dx)
        print(f"{d} (t = {entry.time:g}): particle-scale content {particle_scale_ratio(field):.3f}")


if __name__ == "__main__":
    main()
