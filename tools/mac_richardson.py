#!/usr/bin/python3
"""gfdmix centre lines against a Richardson-extrapolated MAC solution (flows without a table).

The regularised cavity (-lid_profile regularised) has no published reference. tools/mac_cavity.py
converges at second order on it, but at Re = 1000 its N = 80 lines are still about 1.4 % of the
range from the limit. Two saved MAC solutions on N and 2N cells (tools/mac_cavity.py --save) give
the extrapolation r = (4 m_2N - m_N) / 3 at Ghia's 17 points of each centre line; this script scores
the two MAC solutions and gfdmix snapshots against it, with the measure of
tools/cavity_centerlines.py: max |f - r| / range(r), and prints the signed difference at every point.

    tools/mac_richardson.py --re 1000 --lid regularised output/mac/n40.npz output/mac/n80.npz \\
        --runs output/s7/reg1000_0025:45 output/s7/reg1000_0025:60
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import cavity_centerlines  # noqa: E402
import mac_cavity  # noqa: E402
import xdmf_reader  # noqa: E402


def load_mac(path, re, lid, ramp=mac_cavity.LID_RAMP):
    n = int(np.load(path)["u"].shape[1])  # u is (N + 1) x N: N cells in y
    solver = mac_cavity.MacCavity(n, re, lid, ramp)
    solver.load(path)
    return solver


def lines_at_points(solver, points):
    return {"u": mac_cavity.lagrange4(*solver.u_line(), points["u"]),
            "v": mac_cavity.lagrange4(*solver.v_line(), points["v"])}


def extrapolate(coarse, fine, points):
    """(4 m_2N - m_N) / 3 at the points: the limit of a second-order solution, to the next order."""
    if fine.n != 2 * coarse.n:
        raise SystemExit(f"the fine MAC solution has N = {fine.n}, expected twice the coarse N = {coarse.n}")
    mc, mf = lines_at_points(coarse, points), lines_at_points(fine, points)
    return mc, mf, {k: (4 * mf[k] - mc[k]) / 3 for k in ("u", "v")}


def gfdmix_lines(run, re):
    """Sampled centre lines of a run, given as FOLDER or FOLDER:TIME."""
    folder, _, t = run.partition(":")
    xmf = Path(folder) / "gfdmix.xmf"
    series = xdmf_reader.read_series(xmf)
    entry = xdmf_reader.entry_at(series, float(t)) if t else xdmf_reader.last_entry(series)
    snapshot = xdmf_reader.load_snapshot(xmf, entry)
    lines = cavity_centerlines.compare(snapshot, re)["references"]["ghia1982"]["lines"]
    return snapshot.time, {k: np.asarray(lines[k]["sampled"]) for k in ("u", "v")}


def report(label, lines, ref, points, per_point):
    cells, rows = [], []
    for k in ("u", "v"):
        diff = 100 * (lines[k] - ref[k]) / (ref[k].max() - ref[k].min())
        at = points[k][np.argmax(np.abs(diff))]
        cells.append(f"{k} {np.abs(diff).max():.2f} % (at {at:.3f})")
        rows.append(f"    {k}: " + " ".join(f"{x:.3f}:{d:+.2f}" for x, d in zip(points[k], diff)))
    print(f"{label}: " + "  ".join(cells))
    if per_point:
        print("\n".join(rows))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("coarse", type=Path, help="MAC solution on N cells (tools/mac_cavity.py --save)")
    p.add_argument("fine", type=Path, help="MAC solution on 2N cells")
    p.add_argument("--re", type=int, default=1000, choices=(100, 1000))
    p.add_argument("--lid", choices=mac_cavity.LIDS, default="regularised")
    p.add_argument("--lid_ramp", type=float, default=mac_cavity.LID_RAMP, help="ramp width of --lid ramped")
    p.add_argument("--runs", nargs="*", default=[], help="gfdmix output folders, each optionally :TIME")
    p.add_argument("--points", action="store_true", help="print the signed difference at every point")
    a = p.parse_args(argv)
    coarse, fine = load_mac(a.coarse, a.re, a.lid, a.lid_ramp), load_mac(a.fine, a.re, a.lid, a.lid_ramp)
    ghia = cavity_centerlines.load_references(a.re)["ghia1982"]
    points = {k: np.asarray(ghia[k][0]) for k in ("u", "v")}
    mc, mf, ref = extrapolate(coarse, fine, points)
    print(f"Re = {a.re}, {a.lid} lid; reference (4 m{fine.n} - m{coarse.n}) / 3; max |f - ref| / range(ref)")
    report(f"MAC N = {coarse.n}", mc, ref, points, a.points)
    report(f"MAC N = {fine.n}", mf, ref, points, a.points)
    for run in a.runs:
        t, lines = gfdmix_lines(run, a.re)
        report(f"{run.partition(':')[0]} (t = {t:g})", lines, ref, points, a.points)


if __name__ == "__main__":
    main()
