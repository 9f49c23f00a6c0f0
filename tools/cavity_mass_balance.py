#!/usr/bin/env python3
"""Mass balance of a cavity snapshot: where the divergence left after the projection sits, and the
net flux it drives through the centre lines.

For an incompressible flow the flux of u through x = 0.5 and of v through y = 0.5 is zero. A
residual divergence after the projection is a mass source; a source near one lid corner and a sink
near the other drive a net flux through every vertical line equal to their strength. This tool
reports, for the snapshot nearest --time (default: the last):

- the sum of div(u) dV (dV = dx^2 per fluid particle, from the 'divergence' field gfdmix writes)
  over the four corner squares of side --corner and over the rest of the cavity;
- the net flux through the two centre lines, integrated from the quadratic MLS reconstruction of
  tools/cavity_centerlines.py on its dense sample.

    /usr/bin/python3 tools/cavity_mass_balance.py output/cavity_single_re1000 --re 1000
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import cavity_centerlines  # noqa: E402
import xdmf_reader  # noqa: E402


def corner_sources(snapshot, corner):
    kind = np.asarray(snapshot.attributes["kind"]).ravel()
    fluid = kind == cavity_centerlines.KINDS_USED[0]
    div = np.asarray(snapshot.attributes["divergence"]).ravel()
    x, y = snapshot.position[:, 0], snapshot.position[:, 1]
    dv = 1.0 / fluid.sum()  # the particles share the unit cavity
    regions = {
        "top-left": (x < corner) & (y > 1 - corner),
        "top-right": (x > 1 - corner) & (y > 1 - corner),
        "bottom-left": (x < corner) & (y < corner),
        "bottom-right": (x > 1 - corner) & (y < corner),
    }
    rest = np.ones_like(fluid)
    for mask in regions.values():
        rest &= ~mask
    regions["rest"] = rest
    return {name: float((div[fluid & mask] * dv).sum()) for name, mask in regions.items()}


def centre_fluxes(snapshot, re):
    record = cavity_centerlines.compare(snapshot, re)
    return {line: float(np.trapz(record["dense"][line]["sampled"], record["dense"][line]["coordinate"]))
            for line in ("u", "v")}, record["time"]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("output_dir", type=Path, help="folder holding gfdmix.xmf and its snapshots")
    p.add_argument("--re", type=int, default=1000, help="Reynolds number (selects the reference tables)")
    p.add_argument("--time", type=float, help="snapshot time (nearest is taken; default: last)")
    p.add_argument("--corner", type=float, default=0.15, help="side of the corner squares (default 0.15)")
    a = p.parse_args(argv)
    xmf = a.output_dir / "gfdmix.xmf"
    entries = xdmf_reader.read_series(xmf)
    entry = xdmf_reader.last_entry(entries) if a.time is None else xdmf_reader.entry_at(entries, a.time)
    snapshot = xdmf_reader.load_snapshot(xmf, entry)
    sources = corner_sources(snapshot, a.corner)
    fluxes, t = centre_fluxes(snapshot, a.re)
    print(f"{a.output_dir} at t = {t:g}")
    print("  sum div(u) dV: " + ", ".join(f"{k} {v:+.5f}" for k, v in sources.items()))
    print(f"  net flux: u through x = 0.5 {fluxes['u']:+.5f}, v through y = 0.5 {fluxes['v']:+.5f}")


if __name__ == "__main__":
    main()
