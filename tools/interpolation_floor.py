#!/usr/bin/python3
"""The centre-line error that the MLS reconstruction of tools/cavity_centerlines.py makes on its own.

Usage:
    tools/interpolation_floor.py [--dx 0.05 0.025 0.0125] [--jitter 0] [--markdown FILE | --no-markdown]
    tools/interpolation_floor.py --dx 0.05 --field FINER_RUN_DIR [--time T]

For each spacing dx it builds the solver's initial cavity layout: fluid particles at ((i + 1/2) dx,
(j + 1/2) dx) and wall particles (kind 1) on the four boundary lines at k dx, carrying the wall velocity
(1, 0) on the lid y = 1 for 0 < x < 1 and 0 elsewhere (the lid corners (0, 1) and (1, 1) are stationary).
Every fluid particle carries the exact Re = 1000 solution, as far as it is known: the 2-D field off the
centre lines is not tabulated, so a fluid particle gets u = U(y) and v = V(x), with U and V natural cubic
splines through Botella & Peyret's u(y) and v(x) centre-line tables (cases/reference/). The u-line is then
sampled from a field that is constant in x, the v-line from one constant in y; on the walls the lines meet
(y = 0, 1 for u; x = 0, 1 for v) the splines take the wall values, so the wall particles agree with them.
The centre lines are then reconstructed exactly as tools/cavity_centerlines.py does it (same kernel,
support, detected h and error measure), with the linear and the quadratic fit, and scored against
Botella's table. Since every particle is exact, the error is the reconstruction's alone: the floor below
which a solver's score at that spacing, by this measure, is not to be expected.

--jitter F moves the fluid particles by up to +-F dx (uniform, fixed seed), as a disordered cloud after
the particles have moved. The Markdown page (default docs/interpolation_floor.md) is written only for the
regular layout (--jitter 0) unless --markdown is given explicitly. The page also scores the same exact
field against Ghia (whose own error is then in the floor) and scans the smoothing length.

--field DIR takes a finer run's velocity instead of the splines: its own reconstruction (h = its spacing)
placed on each layout at dx, which varies across the lines as the true field does; the coarse lines are
compared with the finer field's own lines and printed (no page).
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.dont_write_bytecode = True                 # leave no __pycache__ in the source tree
sys.path.insert(0, str(Path(__file__).resolve().parent))
import cavity_centerlines as cc  # noqa: E402
import xdmf_reader  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_DX = (0.05, 0.025, 0.0125)
DEFAULT_PAGE = ROOT / "docs" / "interpolation_floor.md"
REFERENCE = "botella1998"
YARDSTICK = "ghia1982"                          # the paper's reference: its own error is in this floor
H_FACTORS = (0.8, 0.9, 1.0, 1.2)                # --h / dx of the smoothing-length scan
SEED = 3


def natural_cubic_spline(x, y):
    """Interpolating cubic spline with zero second derivative at both ends; returns a callable."""
    try:
        from scipy.interpolate import CubicSpline
    except ImportError:
        return _numpy_natural_spline(np.asarray(x, float), np.asarray(y, float))
    return CubicSpline(x, y, bc_type="natural")


def _numpy_natural_spline(x, y):
    """The same spline without scipy: solve the tridiagonal system for the knot second derivatives."""
    n, d = len(x), np.diff(x)
    a = np.zeros((n, n))
    rhs = np.zeros(n)
    a[0, 0] = a[-1, -1] = 1.0
    for i in range(1, n - 1):
        a[i, i - 1:i + 2] = d[i - 1], 2 * (d[i - 1] + d[i]), d[i]
        rhs[i] = 6 * ((y[i + 1] - y[i]) / d[i] - (y[i] - y[i - 1]) / d[i - 1])
    m = np.linalg.solve(a, rhs)

    def spline(t):
        t = np.asarray(t, float)
        k = np.clip(np.searchsorted(x, t) - 1, 0, n - 2)
        h, s = d[k], t - x[k]
        slope = (y[k + 1] - y[k]) / h - h * (2 * m[k] + m[k + 1]) / 6
        return y[k] + s * (slope + s * (m[k] / 2 + s * (m[k + 1] - m[k]) / (6 * h)))
    return spline


def cavity_layout(dx, jitter=0.0, seed=SEED):
    """Positions (N x 3), kinds and wall velocities of the solver's initial layout at spacing dx."""
    n = round(1 / dx)
    if abs(n * dx - 1) > 1e-9:
        raise SystemExit(f"dx = {dx} does not divide the unit cavity")
    g = (np.arange(n) + 0.5) * dx
    fluid = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    if jitter:
        fluid += np.random.default_rng(seed).uniform(-jitter * dx, jitter * dx, fluid.shape)
    s = np.arange(n) * dx
    wall = np.concatenate([np.column_stack([s, 0 * s]), np.column_stack([1 + 0 * s, s]),
                           np.column_stack([1 - s, 1 + 0 * s]), np.column_stack([0 * s, 1 - s])])
    lid = (np.abs(wall[:, 1] - 1) < 1e-12) & (wall[:, 0] > 1e-12) & (wall[:, 0] < 1 - 1e-12)
    wall_velocity = np.zeros((len(wall), 2))
    wall_velocity[lid, 0] = 1.0
    pos = np.concatenate([fluid, wall])
    kind = np.repeat([0, 1], [len(fluid), len(wall)]).astype(np.int32)
    return np.column_stack([pos, np.zeros(len(pos))]), kind, wall_velocity


def floor_snapshot(dx, jitter=0.0):
    """A snapshot of the layout with every fluid particle carrying the spline of Botella's lines."""
    refs = cc.load_references(1000)[REFERENCE]
    u_of_y, v_of_x = natural_cubic_spline(*refs["u"]), natural_cubic_spline(*refs["v"])
    pos, kind, wall_velocity = cavity_layout(dx, jitter)
    velocity = np.zeros((len(pos), 3))
    fluid = kind == 0
    velocity[fluid, 0] = u_of_y(pos[fluid, 1])
    velocity[fluid, 1] = v_of_x(pos[fluid, 0])
    velocity[~fluid, :2] = wall_velocity
    return xdmf_reader.Snapshot(0.0, pos, {"velocity": velocity, "kind": kind})


def field_floor(dxs, field_dir, time=None, jitter=0.0):
    """The floor on a 2D field: a finer run's velocity (its own MLS reconstruction, h = its spacing)
    placed on each layout at dx, the centre lines reconstructed from it, and compared with the finer
    field's own lines. Unlike the splines this field varies across the lines. {dx: {line: (coords,
    normalised differences)}}, normalised by the range of Botella's line."""
    xmf = Path(field_dir) / "gfdmix.xmf"
    entries = xdmf_reader.read_series(xmf)
    fine = xdmf_reader.load_snapshot(xmf, xdmf_reader.last_entry(entries) if time is None
                                     else xdmf_reader.entry_at(entries, time))
    kind = np.asarray(fine.attributes["kind"]).ravel()
    keep = np.isin(kind, cc.KINDS_USED)
    pts, vel, h_fine = fine.position[keep, :2], np.asarray(fine.attributes["velocity"])[keep, :2], cc.mean_spacing(kind)
    refs = cc.load_references(1000)[REFERENCE]
    out = {}
    for dx in dxs:
        pos, lay_kind, wall_velocity = cavity_layout(dx, jitter)
        velocity = np.zeros((len(pos), 3))
        fluid = lay_kind == 0
        for c in (0, 1):
            velocity[fluid, c] = cc.mls(pts, vel[:, c], pos[fluid, :2], h_fine)[0]
        velocity[~fluid, :2] = wall_velocity
        coarse = xdmf_reader.Snapshot(fine.time, pos, {"velocity": velocity, "kind": lay_kind})
        record = cc.compare(coarse, 1000)
        out[dx] = {}
        for c, line in enumerate("uv"):
            coords, values = refs[line]
            truth = cc.mls(pts, vel[:, c], cc.line_points(line, coords), h_fine)[0]
            sampled = np.asarray(record["references"][REFERENCE]["lines"][line]["sampled"])
            out[dx][line] = (coords, (sampled - truth) / (values.max() - values.min()))
    return fine.time, h_fine, out


def print_field_floor(result, field_dir):
    time, h_fine, out = result
    print(f"2D floor on the field of {field_dir} (t = {time:g}, its own h = {h_fine:.4g}), quadratic fit, "
          "coarse reconstruction minus the field's own line, % of Botella's range:")
    for dx, lines in out.items():
        for line, (coords, diff) in lines.items():
            k = int(np.argmax(np.abs(diff)))
            name = "y" if line == "u" else "x"
            print(f"  dx {dx:g} {line}-line: max {100 * abs(diff[k]):.2f} % at {name} = {coords[k]:.4f}; "
                  + " ".join(f"{c:.4f}:{100 * d:+.2f}" for c, d in zip(coords, diff)))


def measure(dxs, jitter=0.0):
    """{dx: {fit: record}} of cavity_centerlines.compare on the exact-valued layouts."""
    out = {}
    for dx in dxs:
        snap = floor_snapshot(dx, jitter)
        out[dx] = {fit: cc.compare(snap, 1000, fit=fit) for fit in cc.FITS}
    return out


def h_scan(dxs, jitter=0.0):
    """{dx: {h/dx: record}} of the quadratic fit at the smoothing lengths H_FACTORS dx."""
    return {dx: {f: cc.compare(floor_snapshot(dx, jitter), 1000, h=f * dx) for f in H_FACTORS} for dx in dxs}


def scan_rows(scan):
    """Per dx and h: the larger line's max against Botella and Ghia, and the line and point deciding it."""
    table = []
    for dx, by_h in scan.items():
        for f, record in by_h.items():
            cells = [f"{dx:g}", f"{f:g} dx"]
            for name in (REFERENCE, YARDSTICK):
                ref = record["references"][name]
                line = ref["lines"][ref["worst_line"]]
                cells += [f"{100 * ref['worst_max']:.2f} %", f"{ref['worst_line']}, {line['coordinate_name']} = {line['at']:.4f}"]
            table.append(cells)
    return table


SCAN_HEADER = ("dx", "h", "Botella max", "where", "Ghia max", "where")


def rows(results):
    table = []
    for dx, by_fit in results.items():
        for fit, record in by_fit.items():
            lines = record["references"][REFERENCE]["lines"]
            cells = [f"{dx:g}", f"{record['h']:.5f}", fit]
            for line in ("u", "v"):
                e = lines[line]
                cells += [f"{100 * e['max']:.3f} %", f"{e['coordinate_name']} = {e['at']:.4f}",
                          f"{100 * e['rms']:.3f} %"]
            cells.append(str(len(record["fallbacks"])))
            table.append(cells)
    return table


HEADER = ("dx", "h", "fit", "u max/range", "at", "u RMS/range", "v max/range", "at", "v RMS/range",
          "fallbacks to a lower fit")


def print_table(results, jitter):
    print(f"Interpolation floor against {cc.load_references(1000)[REFERENCE]['short']}, Re = 1000, "
          f"fluid jitter +-{jitter:g} dx")
    table = [HEADER] + rows(results)
    widths = [max(len(r[i]) for r in table) for i in range(len(HEADER))]
    for r in table:
        print("  ".join(cell.ljust(w) for cell, w in zip(r, widths)).rstrip())


def markdown_table(header, table):
    """The lines of a Markdown table."""
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)] + ["| " + " | ".join(r) + " |" for r in table]


def command_line(argv):
    return " ".join(["tools/interpolation_floor.py"] + list(argv))


def write_markdown(results, scan, jitter, argv, path):
    n_particles = {dx: by_fit["linear"]["particles_used"] for dx, by_fit in results.items()}
    worst = {fit: [by_fit[fit]["references"][REFERENCE]["worst_max"] for by_fit in results.values()]
             for fit in cc.FITS}
    text = [
        "# Interpolation floor of the cavity centre-line comparison",
        "",
        "How large the centre-line error of `tools/cavity_centerlines.py` is when every particle carries the",
        "exact solution, i.e. the error of the particle-to-line reconstruction alone. Produced by",
        "",
        "```",
        f"/usr/bin/python3 {command_line(argv)}",
        "```",
        "",
        "which rewrites this page. Setup (details in the script's docstring): the solver's initial layout,",
        "fluid particles at ((i + 1/2) dx, (j + 1/2) dx)"
        + (f" moved by up to ±{jitter:g} dx" if jitter else "")
        + " and wall particles on the boundary lines at k dx carrying the",
        "wall velocity (lid y = 1: (1, 0) for 0 < x < 1; lid corners and other walls: 0); every fluid particle",
        "carries u = U(y), v = V(x), with U and V natural cubic splines through Botella & Peyret's Re = 1000",
        "centre-line tables. The lines are then reconstructed and scored exactly as the tool does it (quintic",
        "kernel, support 3h, h = detected fluid spacing sqrt(1 / N_fluid) = dx, error = difference at",
        "the 17 points / range of Botella's line).",
        "",
        *markdown_table(HEADER, rows(results)),
        "",
        "Particles used (fluid + wall): " + ", ".join(f"{n} at dx = {dx:g}" for dx, n in n_particles.items())
        + ".",
        "",
        "**This is a lower bound for how well any solver can score at that spacing with this measure.** A",
        "solver's centre-line error at a given dx, reconstructed with the same fit, should not be expected",
        "below the floor of that dx and fit; only the part of an error above it says something about the",
        "solver. Three qualifications: (i) it is a floor for the expected score, not a strict inequality: at a",
        "single point a solver error of the opposite sign can cancel part of the reconstruction error;",
        "(ii) the reference field is constant across each line, so the true field's curvature across the line",
        "(in x for the u-line, in y for the v-line) is not in it and the real floor can be somewhat higher;",
        "(iii) between Botella's 17 points the spline is only one smooth interpolant of the true profile, which",
        "may bend more sharply, in particular in the lid shear layer above y = 0.9766.",
        "",
        "The linear fit is exact only for linear fields, so it smooths the profile's curvature over the 3h",
        "support; the quadratic fit is exact for quadratic fields and removes that leading term, and the cubic",
        "fit the next. Ratios of the larger of the two lines' max floors per halving of dx: "
        + "; ".join(f"{fit} " + ", ".join(f"{a / b:.1f}" for a, b in zip(worst[fit], worst[fit][1:]))
                    for fit in cc.FITS) + ".",
        "The cubic fit does not lower the floor where the scores are decided (the u-line's lid layer at",
        "dx = 0.025, the v-line's wall jet at 0.05; both are next to a wall, where the support is one-sided;",
        "why it is worse there was not looked into). `tools/cavity_centerlines.py` uses the quadratic fit by default",
        "(`--fit linear` for the old one, `--fit cubic` for checks);",
        "quote the floor of the fit and dx used beside every centre-line result (`docs/verification.md`).",
        "",
        "## The same exact field scored against Ghia, and the smoothing length",
        "",
        "Against Ghia et al. (1982) the floor holds Ghia's own error as well: at Re = 1000 its v-line is up to",
        "2.1 % of the range off Botella's near x = 0.95 (docs/verification.md, \"References\"). The quadratic",
        "fit at the smoothing lengths h = 0.8, 0.9, 1.0 (the tool's default) and 1.2 dx, the larger of the two",
        "lines and the point deciding it:",
        "",
        *markdown_table(SCAN_HEADER, scan_rows(scan)),
    ]
    d0 = max(scan)                             # the coarsest spacing, where the score is decided
    default = scan[d0][1.0]["references"]
    text += [
        "",
        f"So at dx = {d0:g} the exact solution itself, reconstructed with the default fit, scores "
        f"{100 * default[YARDSTICK]['worst_max']:.2f} % against",
        f"Ghia and {100 * default[REFERENCE]['worst_max']:.2f} % against Botella. At the wall jet (x = 0.95–0.97) "
        "the two errors add: the",
        "reconstruction makes v more negative than Botella's, and Ghia's v is less negative than Botella's. A",
        "solver's score against Ghia at this spacing is therefore not to be expected below that number with this",
        "measure, whatever its accuracy, unless its own error there has the opposite sign. The floor against",
        "Botella depends less on h. The tool keeps h = dx: choosing h by a score against Ghia would fit the",
        "measure to Ghia's error rather than to the solution.",
    ]
    Path(path).write_text("\n".join(text) + "\n")


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--dx", type=float, nargs="+", default=list(DEFAULT_DX),
                   help="particle spacings (default 0.05 0.025 0.0125)")
    p.add_argument("--jitter", type=float, default=0.0,
                   help="fluid particle jitter as a fraction of dx (default 0: the regular layout)")
    p.add_argument("--markdown", type=Path, help=f"write the page here (default {DEFAULT_PAGE.relative_to(ROOT)}"
                                                 " for the regular layout)")
    p.add_argument("--no-markdown", action="store_true", help="print the table only")
    p.add_argument("--field", type=Path, help="also measure the floor on the 2D velocity field of this finer run's"
                                              " output folder (its last snapshot, or --time); printed only")
    p.add_argument("--time", type=float, help="with --field: the snapshot time (nearest is taken)")
    args = p.parse_args(argv)
    if not 0 <= args.jitter < 0.5:
        raise SystemExit("--jitter must be in [0, 0.5)")
    if args.field:
        print_field_floor(field_floor(args.dx, args.field, args.time, args.jitter), args.field)
        return 0
    results = measure(args.dx, args.jitter)
    print_table(results, args.jitter)
    page = args.markdown or (DEFAULT_PAGE if args.jitter == 0 else None)
    if page and not args.no_markdown:
        write_markdown(results, h_scan(args.dx, args.jitter), args.jitter, argv, page)
        print(f"wrote {page}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
