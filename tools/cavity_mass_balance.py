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
  tools/cavity_centerlines.py on its dense sample;
- with --rows, the rms and mean of the divergence by region: the interior (more than 3 dx from every
  wall), the first particle row along each wall (without the 3 dx next to the lid ends), and the
  lid's first row in bands along x, where the lid ends leave their noise.

    /usr/bin/python3 tools/cavity_mass_balance.py output/cavity_single_re1000 --re 1000
"""
import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import cavity_centerlines  # noqa: E402
import xdmf_reader  # noqa: E402


def fluid_divergence(snapshot):
    """Positions, divergence and spacing of the fluid particles (they share the unit cavity). On a
    graded cloud (a 'smoothing_length' attribute, -refine_levels) the spacing is the coarsest one,
    the spacing of a uniform cloud with as many particles per unit area as its coarse level."""
    kind = np.asarray(snapshot.attributes["kind"]).ravel()
    fluid = kind == cavity_centerlines.KINDS_USED[0]
    div = np.asarray(snapshot.attributes["divergence"]).ravel()[fluid]
    x, y = snapshot.position[fluid, 0], snapshot.position[fluid, 1]
    area = cell_areas(snapshot, fluid)
    return x, y, div, math.sqrt(area.max())


def cell_areas(snapshot, fluid):
    """Area each fluid particle stands for: 1/N on a uniform cloud; on a graded one proportional to
    h_i^2 (every level has the same h / spacing), so that the cells tile the unit cavity."""
    if "smoothing_length" not in snapshot.attributes:
        return np.full(int(fluid.sum()), 1.0 / fluid.sum())
    h2 = np.asarray(snapshot.attributes["smoothing_length"]).ravel()[fluid] ** 2
    return h2 / h2.sum()


def corner_sources(x, y, div, dx, corner, area=None):
    """Sum of div(u) dV per corner square; dV = dx^2 unless per-particle areas are given."""
    dv = np.full_like(x, dx * dx) if area is None else area
    regions = {
        "top-left": (x < corner) & (y > 1 - corner),
        "top-right": (x > 1 - corner) & (y > 1 - corner),
        "bottom-left": (x < corner) & (y < corner),
        "bottom-right": (x > 1 - corner) & (y < corner),
    }
    rest = np.ones_like(x, dtype=bool)
    for mask in regions.values():
        rest &= ~mask
    regions["rest"] = rest
    return {name: float((div[mask] * dv[mask]).sum()) for name, mask in regions.items()}


LID_BANDS = (0.0, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 1.0)


def divergence_by_region(x, y, div, dx, end_zone=3.0):
    """(name, rms, mean, count) of the divergence of fluid particles at (x, y) by region. A particle is
    in the first row of a wall when it is at most dx from it; the regions along the walls leave out the
    particles within end_zone dx of a lid end (0, 1) or (1, 1); the lid bands keep them."""
    wall_distance = np.minimum.reduce([x, 1 - x, y, 1 - y])
    away_from_ends = np.minimum(np.hypot(x, y - 1), np.hypot(x - 1, y - 1)) > end_zone * dx
    rows = {"lid": 1 - y <= dx, "bottom": y <= dx, "left": x <= dx, "right": 1 - x <= dx}
    regions = [("interior (> 3 dx from the walls)", wall_distance > 3 * dx)]
    regions += [(f"first row, {name}", mask & away_from_ends) for name, mask in rows.items()]
    regions += [(f"lid first row, {a:.1f} <= x < {b:.1f}", rows["lid"] & (x >= a) & (x < b))
                for a, b in zip(LID_BANDS[:-1], LID_BANDS[1:])]
    out = []
    for name, mask in regions:
        d = div[mask]
        out.append((name, float(np.sqrt((d ** 2).mean())) if d.size else float("nan"),
                    float(d.mean()) if d.size else float("nan"), int(d.size)))
    return out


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
    p.add_argument("--rows", action="store_true", help="also the divergence by region (interior, first rows, lid bands)")
    a = p.parse_args(argv)
    xmf = a.output_dir / "gfdmix.xmf"
    entries = xdmf_reader.read_series(xmf)
    entry = xdmf_reader.last_entry(entries) if a.time is None else xdmf_reader.entry_at(entries, a.time)
    snapshot = xdmf_reader.load_snapshot(xmf, entry)
    fluid = fluid_divergence(snapshot)
    kind = np.asarray(snapshot.attributes["kind"]).ravel()
    sources = corner_sources(*fluid, a.corner, cell_areas(snapshot, kind == cavity_centerlines.KINDS_USED[0]))
    fluxes, t = centre_fluxes(snapshot, a.re)
    print(f"{a.output_dir} at t = {t:g}")
    print("  sum div(u) dV: " + ", ".join(f"{k} {v:+.5f}" for k, v in sources.items()))
    print(f"  net flux: u through x = 0.5 {fluxes['u']:+.5f}, v through y = 0.5 {fluxes['v']:+.5f}")
    if a.rows:
        for name, rms, mean, count in divergence_by_region(*fluid):
            print(f"  div(u) {name}: rms {rms:.3f}, mean {mean:+.3f} ({count} particles)")


if __name__ == "__main__":
    main()
