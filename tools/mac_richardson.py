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

With --dt_sequence the runs are three of one spacing at time steps dt, dt/2 and dt/4 (CFL c, c/2,
c/4), compared at the same time: at every point it prints the observed order in dt,
p = log2(d1 / d2) from the differences d1 = e(dt) - e(dt/2) and d2 = e(dt/2) - e(dt/4), and the
limit dt -> 0 of the error, e(dt/4) - d2 / (2^p - 1), the spatial error of that spacing. Where p is
not defined (d1, d2 of opposite sign or d2 at round-off) or outside [0.5, 4], the first-order
limit 2 e(dt/4) - e(dt/2) is printed instead, marked with a *.

    tools/mac_richardson.py --re 1000 --lid ramped output/mac/ramp_re1000_n80.npz output/mac/ramp_re1000_n160.npz \\
        --runs output/ramp/m0025:30 output/ramp/m0025_cfl01:30 output/ramp/m0025_cfl005:30 --dt_sequence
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
    signed = signed_errors(lines, ref)
    for k in ("u", "v"):
        diff = signed[k]
        at = points[k][np.argmax(np.abs(diff))]
        cells.append(f"{k} {np.abs(diff).max():.2f} % (at {at:.3f})")
        rows.append(f"    {k}: " + " ".join(f"{x:.3f}:{d:+.2f}" for x, d in zip(points[k], diff)))
    print(f"{label}: " + "  ".join(cells))
    if per_point:
        print("\n".join(rows))
    return signed


def time_limit(e1, e2, e3, order_range=(0.5, 4.0), tiny=1e-3):
    """Observed order in dt and the dt -> 0 limit from errors at dt, dt/2, dt/4 (arrays, in %).

    Returns (p, limit, observed): p is NaN where it is not defined; where it is not defined or out
    of order_range the limit is the first-order one and observed is False there."""
    e1, e2, e3 = (np.asarray(e, dtype=float) for e in (e1, e2, e3))
    d1, d2 = e1 - e2, e2 - e3
    defined = (d1 * d2 > 0) & (np.abs(d2) > tiny)
    p = np.full(e1.shape, np.nan)
    p[defined] = np.log2(d1[defined] / d2[defined])
    observed = defined & (p >= order_range[0]) & (p <= order_range[1])
    limit = 2 * e3 - e2
    limit[observed] = e3[observed] - d2[observed] / (2 ** p[observed] - 1)
    return p, limit, observed


def report_dt_sequence(errors, points):
    """errors: three dicts u / v -> signed % at the points, for dt, dt/2, dt/4."""
    for k in ("u", "v"):
        p, limit, observed = time_limit(*(e[k] for e in errors))
        print(f"dt -> 0, {k}-line: max |limit| {np.abs(limit).max():.2f} % (at {points[k][np.argmax(np.abs(limit))]:.3f})")
        print("    point   e(dt)  e(dt/2) e(dt/4)  order   limit")
        for i, x in enumerate(points[k]):
            order = f"{p[i]:6.2f}" if np.isfinite(p[i]) else "     -"
            mark = " " if observed[i] else "*"
            print(f"    {x:.3f} {errors[0][k][i]:+7.2f} {errors[1][k][i]:+7.2f} {errors[2][k][i]:+7.2f} {order} {limit[i]:+7.2f}{mark}")


def signed_errors(lines, ref):
    return {k: 100 * (lines[k] - ref[k]) / (ref[k].max() - ref[k].min()) for k in ("u", "v")}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("coarse", type=Path, help="MAC solution on N cells (tools/mac_cavity.py --save)")
    p.add_argument("fine", type=Path, help="MAC solution on 2N cells")
    p.add_argument("--re", type=int, default=1000, choices=(100, 1000))
    p.add_argument("--lid", choices=mac_cavity.LIDS, default="regularised")
    p.add_argument("--lid_ramp", type=float, default=mac_cavity.LID_RAMP, help="ramp width of --lid ramped")
    p.add_argument("--runs", nargs="*", default=[], help="gfdmix output folders, each optionally :TIME")
    p.add_argument("--points", action="store_true", help="print the signed difference at every point")
    p.add_argument("--dt_sequence", action="store_true",
                   help="the three runs are at dt, dt/2, dt/4: print the observed order in dt and the limit dt -> 0")
    a = p.parse_args(argv)
    if a.dt_sequence and len(a.runs) != 3:
        raise SystemExit(f"--dt_sequence takes three runs (dt, dt/2, dt/4), got {len(a.runs)}")
    coarse, fine = load_mac(a.coarse, a.re, a.lid, a.lid_ramp), load_mac(a.fine, a.re, a.lid, a.lid_ramp)
    ghia = cavity_centerlines.load_references(a.re)["ghia1982"]
    points = {k: np.asarray(ghia[k][0]) for k in ("u", "v")}
    mc, mf, ref = extrapolate(coarse, fine, points)
    print(f"Re = {a.re}, {a.lid} lid; reference (4 m{fine.n} - m{coarse.n}) / 3; max |f - ref| / range(ref)")
    report(f"MAC N = {coarse.n}", mc, ref, points, a.points)
    report(f"MAC N = {fine.n}", mf, ref, points, a.points)
    errors = []
    for run in a.runs:
        t, lines = gfdmix_lines(run, a.re)
        errors.append(report(f"{run.partition(':')[0]} (t = {t:g})", lines, ref, points, a.points))
    if a.dt_sequence:
        report_dt_sequence(errors, points)


if __name__ == "__main__":
    main()
