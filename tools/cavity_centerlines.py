#!/usr/bin/python3
"""Compare a gfdmix lid-driven cavity run with the Ghia (1982) and Botella & Peyret (1998) centre lines.

Usage:
    tools/cavity_centerlines.py OUTPUT_DIR [--re 1000] [--time T] [--h H] [--fit {linear,quadratic,cubic}]
                                [--png FILE] [--table FILE] [--json FILE] [--label TEXT]

Reads `OUTPUT_DIR/gfdmix.xmf` (tools/xdmf_reader.py), takes the snapshot at the last time (or the one
nearest --time), and samples u(y) on x = 0.5 and v(x) on y = 0.5 at the reference points.

Interpolation (particles -> sample point x): moving least squares. The value at x is a0 of the fit
f(x_j) ~ a0 + a.p(x_j - x) that minimises sum_j W(|x_j - x|, h) (f_j - a0 - a.p(x_j - x))^2, with W the
quintic kernel of the paper's eq. (8), support 3h (its normalisation constant cancels, so it is left out),
and p the basis without its constant:
    --fit quadratic (default): p(r) = (rx, ry, rx^2, rx ry, ry^2), exact for quadratic fields;
    --fit linear:              p(r) = (rx, ry), exact for linear fields;
    --fit cubic:               the quadratic basis and rx^3, rx^2 ry, rx ry^2, ry^3, exact for cubic fields.
Offsets are scaled by h so the moment matrix is O(1). The linear fit smooths a profile's curvature over the
support, which at the coarse spacings costs several per cent of the velocity range on its own
(docs/interpolation_floor.md); the quadratic fit removes that leading error. Neither needs a particle at the
sample point. The cubic fit is for checks: next to the walls, where the cavity scores are decided, its floor
is not lower than the quadratic's (docs/interpolation_floor.md). Where a moment
matrix is singular or ill-conditioned (condition number above 1e10, or fewer neighbours than basis
functions) the next lower fit is used at that point (cubic -> quadratic -> linear), with a warning on stderr
and an entry in the JSON's "fallbacks" naming the fit used; a singular linear fit (fewer than 3 non-collinear neighbours) is an error,
never a silent value. Particles used: fluid and wall (kind 0, 1); wall particles carry the wall velocity, so
the fit sees the boundary condition. Dummy particles (kind 2) are skipped: they hold extrapolated values,
not the solution. h is the detected fluid spacing sqrt(cavity area / N_fluid) unless --h is given: the
solver's fluid lattice ((i + 1/2) dx, (j + 1/2) dx) tiles the cavity on its own, so this is its dx, and the
cavity case sets h = dx (-h_factor 1).

Error measure (../shared/notes/method.md, section 7), per reference and per line:
    max_k |u(y_k) - u_ref(y_k)| / (max u_ref - min u_ref)   and the RMS of the same normalised differences.
All 17 points count, the wall points (0 and 1) included. Ghia is reported because the paper uses it; for
Re = 1000 Botella & Peyret is reported too and is the one to judge convergence by (docs/verification.md).
"""
import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import xdmf_reader  # noqa: E402

REFERENCE_DIR = Path(__file__).resolve().parent.parent / "cases" / "reference"
GHIA_RE = (100, 1000, 3200, 5000, 7500, 10000)
CORRECTED = {3200, 10000}          # Ghia's printed u tables with a misprint (cases/reference/README.md)
SUPPORT = 3.0                      # kernel support radius in units of h, eq. (8)
KINDS_USED = (0, 1)                # fluid, wall; dummies (2) are skipped
FITS = ("linear", "quadratic", "cubic")          # each fit falls back to the one before it
BASIS = {"linear": "1, dx, dy", "quadratic": "1, dx, dy, dx^2, dx dy, dy^2",
         "cubic": "1, dx, dy, dx^2, dx dy, dy^2, dx^3, dx^2 dy, dx dy^2, dy^3"}
CONDITION_LIMIT = 1e10             # moment matrices worse than this count as singular
DENSE_POINTS = 201


def quintic_kernel(q):
    """Eq. (8) without its normalisation constant (it cancels in the MLS fit)."""
    q = np.asarray(q, dtype=float)
    w = np.clip(3 - q, 0, None) ** 5
    w -= 6 * np.clip(2 - q, 0, None) ** 5
    w += 15 * np.clip(1 - q, 0, None) ** 5
    return w


def mean_spacing(kind, area=1.0):
    """sqrt(area per fluid particle): each fluid particle of the lattice ((i + 1/2) dx, (j + 1/2) dx) owns
    one dx^2 cell and the n^2 cells tile the cavity, so this is dx. The wall particles on the boundary
    lines lie on the cells' outer edges and own no area of their own.

    Counting (not nearest-neighbour distances) recovers the initial spacing dx, which the solver's h is
    set from, also after the particles have moved, where the nearest-neighbour distance of a disordered
    cloud would underestimate it by ~15 %.
    """
    n_fluid = np.count_nonzero(kind == 0)
    if n_fluid == 0:
        raise ValueError("no fluid particles (kind 0): cannot detect the spacing, give --h")
    return float(np.sqrt(area / n_fluid))


def mls_basis(r, fit):
    """MLS basis evaluated at the scaled offsets r (n x d); the quadratic and cubic ones are 2D."""
    if fit not in FITS:
        raise ValueError(f"unknown MLS fit {fit!r}: expected one of {', '.join(FITS)}")
    columns = [np.ones(len(r))] + [r[:, i] for i in range(r.shape[1])]
    degree = FITS.index(fit) + 1
    if degree > 1 and r.shape[1] != 2:
        raise ValueError(f"the {fit} MLS basis is 2D only")
    for d in range(2, degree + 1):                 # the monomials rx^(d-k) ry^k of degree d
        columns += [r[:, 0] ** (d - k) * r[:, 1] ** k for k in range(d + 1)]
    return np.column_stack(columns)


def _weighted_fit(r, w, f, fit):
    """a0 of one weighted least-squares fit, or None if its moment matrix is singular; and its condition."""
    basis = mls_basis(r, fit)
    if len(w) < basis.shape[1]:
        return None, float("inf")
    moment = basis.T @ (w[:, None] * basis)
    condition = float(np.linalg.cond(moment))
    if not np.isfinite(condition) or condition > CONDITION_LIMIT:
        return None, condition
    return float(np.linalg.solve(moment, basis.T @ (w * f))[0]), condition


def mls(points, values, targets, h, fit="quadratic"):
    """MLS reconstruction of `values` (length N) at `targets` (M x d); see module docstring.

    Returns (sampled values, fallbacks): fallbacks lists (target index, condition number of the requested
    fit's moment matrix, fit used) for every target where a lower fit had to be used.
    """
    out, fallbacks = np.empty(len(targets)), []
    for m, x in enumerate(targets):
        r = (points - x) / h                       # scaled offsets keep the moment matrix O(1)
        q = np.sqrt((r ** 2).sum(axis=1))
        near = q < SUPPORT
        r, w, f = r[near], quintic_kernel(q[near]), values[near]
        value, condition = _weighted_fit(r, w, f, fit)
        used = fit
        while value is None and used != FITS[0]:
            used = FITS[FITS.index(used) - 1]
            value, _ = _weighted_fit(r, w, f, used)
        if used != fit and value is not None:
            fallbacks.append((m, condition, used))
        if value is None:
            raise ValueError(f"MLS fit at {x} is singular ({near.sum()} neighbours within {SUPPORT:g}h)")
        out[m] = value
    return out, fallbacks


def mls_linear(points, values, targets, h):
    """Linear MLS reconstruction (exact for linear fields)."""
    return mls(points, values, targets, h, "linear")[0]


def mls_quadratic(points, values, targets, h):
    """Quadratic MLS reconstruction (exact for quadratic fields); linear where the quadratic is singular."""
    return mls(points, values, targets, h, "quadratic")[0]


def read_table(path):
    """Two-column reference CSV -> (coordinates, values)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))[1:]
    data = np.array(rows, dtype=float)
    return data[:, 0], data[:, 1]


def load_references(re):
    """{name: {"citation", "u": (y, u), "v": (x, v)}} for the references available at this Re."""
    if re not in GHIA_RE:
        raise SystemExit(f"no Ghia table for Re = {re}; available: {', '.join(map(str, GHIA_RE))}")
    u_file = f"ghia1982_re{re}_u{'_corrected' if re in CORRECTED else ''}.csv"
    refs = {"ghia1982": {"short": "Ghia et al. 1982",
                         "citation": "Ghia, Ghia & Shin (1982), J. Comput. Phys. 48:387-411",
                         "u": read_table(REFERENCE_DIR / u_file),
                         "v": read_table(REFERENCE_DIR / f"ghia1982_re{re}_v.csv")}}
    if re == 1000:
        refs["botella1998"] = {"short": "Botella & Peyret 1998",
                               "citation": "Botella & Peyret (1998), Comput. Fluids 27:421-433",
                               "u": read_table(REFERENCE_DIR / "botella1998_re1000_u.csv"),
                               "v": read_table(REFERENCE_DIR / "botella1998_re1000_v.csv")}
    return refs


def centre_line_extrema(dense):
    """The vortex's strength read off the dense centre lines: u_min on x = 0.5, v_max and v_min on
    y = 0.5, and psi(0.5, y) = int_0^y u dy' (psi = 0 on the walls). At Re = 1000 the vortex centre
    lies 0.03 off the line, so the line's minimum sits above the centre's psi, by about 0.4 % for a
    round vortex of Botella's centre vorticity. psi(0.5, 1) is the net flux through the line, zero
    for a solenoidal field (up to the reconstruction's error)."""
    y, u = np.asarray(dense["u"]["coordinate"]), np.asarray(dense["u"]["sampled"])
    v = np.asarray(dense["v"]["sampled"])
    psi = np.concatenate([[0.0], np.cumsum(0.5 * (u[1:] + u[:-1]) * np.diff(y))])
    return {"u_min": float(u.min()), "v_max": float(v.max()), "v_min": float(v.min()),
            "psi_min_on_x_0.5": float(psi.min()), "psi_at_lid": float(psi[-1])}


def extrema_line(record):
    """One printed line: the extrema and their relative difference from Botella's table (Re = 1000)."""
    got, ref = record["extrema"], record.get("extrema_reference")
    if not ref:
        return (f"extrema: u_min {got['u_min']:.4f}, v_max {got['v_max']:.4f}, v_min {got['v_min']:.4f}, "
                f"min psi on x = 0.5 {got['psi_min_on_x_0.5']:.5f}, net flux {got['psi_at_lid']:.1e}")
    pairs = (("u_min", "u_min"), ("v_max", "v_max"), ("v_min", "v_min"), ("psi_min_on_x_0.5", "psi_vortex"))
    parts = [f"{mine} {got[mine]:.4f} ({100 * (got[mine] / ref[theirs] - 1):+.2f} %)" for mine, theirs in pairs]
    return (f"extrema against Botella & Peyret 1998 (psi: its vortex centre): {', '.join(parts)}; "
            f"net flux through x = 0.5: {got['psi_at_lid']:.1e}")


def line_errors(sampled, reference):
    """Section 7 error of one line: differences normalised by the reference line's range."""
    sampled, reference = np.asarray(sampled, float), np.asarray(reference, float)
    scale = reference.max() - reference.min()
    diff = (sampled - reference) / scale
    k = int(np.argmax(np.abs(diff)))
    return {"range": float(scale), "normalised_difference": diff.tolist(), "max": float(abs(diff[k])),
            "argmax": k, "rms": float(np.sqrt(np.mean(diff ** 2)))}


def line_points(line, coords):
    """Sample points on the centre line: u on x = 0.5 at heights y, v on y = 0.5 at abscissae x."""
    coords = np.asarray(coords, float)
    half = np.full_like(coords, 0.5)
    return np.column_stack([half, coords] if line == "u" else [coords, half])


def compare(snapshot, re, h=None, fit="quadratic"):
    """Sample the snapshot at every reference point and measure the errors; returns the JSON record."""
    if fit not in FITS:
        raise ValueError(f"unknown MLS fit {fit!r}: expected one of {', '.join(FITS)}")
    refs = load_references(re)
    kind = np.asarray(snapshot.attributes["kind"]).ravel()
    keep = np.isin(kind, KINDS_USED)
    points = snapshot.position[keep, :2]
    if np.abs(snapshot.position[:, 2]).max() > 0:
        raise SystemExit("3D snapshot: the cavity centre-line comparison is 2D only")
    velocity = np.asarray(snapshot.attributes["velocity"])[keep, :2]
    h_source = "--h" if h else "fluid spacing sqrt(1 / N_fluid)"
    h = h or mean_spacing(kind)
    component = {"u": 0, "v": 1}
    record = {"time": snapshot.time, "re": re, "h": h, "h_source": h_source, "support": SUPPORT * h,
              "fit": fit, "fit_basis": BASIS[fit], "condition_limit": CONDITION_LIMIT,
              "particles_used": int(keep.sum()), "references": {}, "dense": {}, "fallbacks": []}

    def sample(line, coords, where):
        targets = line_points(line, coords)
        sampled, fallbacks = mls(points, velocity[:, component[line]], targets, h, fit)
        for m, condition, used in fallbacks:
            record["fallbacks"].append({"set": where, "line": line, "point": targets[m].tolist(),
                                        "condition": condition, "used": used})
        if fallbacks:
            shown = ", ".join(f"({targets[m][0]:.4f}, {targets[m][1]:.4f}): {used}"
                              for m, _, used in fallbacks[:5])
            print(f"warning: {where}: {fit} MLS moment matrix singular or ill-conditioned at "
                  f"{len(fallbacks)} point(s), a lower fit used there: {shown}"
                  f"{', ...' if len(fallbacks) > 5 else ''} (all listed in the JSON's fallbacks)",
                  file=sys.stderr)
        return sampled, len(fallbacks)

    dense = np.linspace(0.0, 1.0, DENSE_POINTS)
    for line in component:
        sampled, _ = sample(line, dense, f"dense {line}-line")
        record["dense"][line] = {"coordinate": dense.tolist(), "sampled": sampled.tolist()}
    record["extrema"] = centre_line_extrema(record["dense"])
    if re == 1000:
        with open(REFERENCE_DIR / "botella1998_re1000_extrema.csv", newline="") as f:
            record["extrema_reference"] = {row[0]: float(row[1]) for row in list(csv.reader(f))[1:]}
    for name, ref in refs.items():
        lines = {}
        for line in component:
            coords, values = ref[line]
            sampled, n_fallback = sample(line, coords, f"{name} {line}-line")
            err = line_errors(sampled, values)
            lines[line] = {"coordinate_name": "y" if line == "u" else "x", "coordinate": coords.tolist(),
                           "reference": values.tolist(), "sampled": sampled.tolist(), **err,
                           "at": float(coords[err["argmax"]]), "fallbacks": n_fallback}
        worst = max(lines, key=lambda l: lines[l]["max"])
        record["references"][name] = {"short": ref["short"], "citation": ref["citation"], "lines": lines,
                                      "worst_line": worst, "worst_max": lines[worst]["max"]}
    return record


def table_rows(record):
    rows = []
    for ref in record["references"].values():
        for line, e in ref["lines"].items():
            rows.append((ref["short"], f"{line}({e['coordinate_name']})", f"{100 * e['max']:.2f} %",
                         f"{e['coordinate_name']} = {e['at']:.4f}", f"{100 * e['rms']:.2f} %"))
    return rows


HEADER = ("reference", "line", "max error", "at", "RMS error")


def fit_description(record):
    """E.g. "quadratic MLS fit", with the number of points where it fell back to a lower fit."""
    text = f"{record['fit']} MLS fit"
    n = len(record.get("fallbacks", []))
    return text + (f" (a lower fit at {n} singular point{'s' if n > 1 else ''})" if n else "")


def heading(record):
    return (f"{record['label'] + ': ' if record.get('label') else ''}t = {record['time']:g}, "
            f"Re = {record['re']}, {fit_description(record)}, h = {record['h']:.4g} "
            f"({record['h_source']}), support 3h, {record['particles_used']} fluid+wall particles")


def worst_lines(record):
    """The headline number per reference: the larger of the two lines' max errors."""
    return "; ".join(f"{ref['short']}: {100 * ref['worst_max']:.2f} % ({ref['worst_line']}-line)"
                     for ref in record["references"].values())


def print_table(record):
    rows = [HEADER] + table_rows(record)
    widths = [max(len(r[i]) for r in rows) for i in range(len(HEADER))]
    print(heading(record))
    for r in rows:
        print("  ".join(cell.ljust(w) for cell, w in zip(r, widths)).rstrip())
    print(extrema_line(record))
    print(f"larger of the two lines: {worst_lines(record)}")


def write_markdown(record, path):
    lines = [f"Centre-line errors, {heading(record)}. Error = |u - u_ref| / (max u_ref - min u_ref) "
             f"at the 17 reference points.", "",
             "| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    lines += ["| " + " | ".join(r) + " |" for r in table_rows(record)]
    extrema = extrema_line(record)
    lines += ["", f"Larger of the two lines: {worst_lines(record)}.", "", f"{extrema[0].upper()}{extrema[1:]}."]
    Path(path).write_text("\n".join(lines) + "\n")


def draw_references(record, ax_u, ax_v):
    """The reference points of both centre lines, axis labels, grid and legend."""
    style = {"ghia1982": dict(marker="o", mfc="none", mec="k", ls="none", label="Ghia et al. 1982"),
             "botella1998": dict(marker="x", color="tab:red", ls="none", label="Botella & Peyret 1998")}
    for name, ref in record["references"].items():
        u, v = ref["lines"]["u"], ref["lines"]["v"]
        ax_u.plot(u["reference"], u["coordinate"], **style[name])
        ax_v.plot(v["coordinate"], v["reference"], **style[name])
    ax_u.set(xlabel="u", ylabel="y", title="u on x = 0.5")
    ax_v.set(xlabel="x", ylabel="v", title="v on y = 0.5")
    for ax in (ax_u, ax_v):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)


def write_png(record, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax_u, ax_v) = plt.subplots(1, 2, figsize=(10, 4.5))
    label = record.get("label") or "gfdmix"
    dense = record["dense"]
    # u(y) is drawn with y upwards, as the line runs through the cavity.
    ax_u.plot(dense["u"]["sampled"], dense["u"]["coordinate"], "-", color="tab:blue", label=label)
    ax_v.plot(dense["v"]["coordinate"], dense["v"]["sampled"], "-", color="tab:blue", label=label)
    draw_references(record, ax_u, ax_v)
    fig.suptitle(f"Lid-driven cavity, Re = {record['re']}, t = {record['time']:g}, {fit_description(record)}")
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("output_dir", type=Path, help="folder holding gfdmix.xmf and its snapshots")
    p.add_argument("--re", type=int, default=1000, help="Reynolds number of the reference (default 1000)")
    p.add_argument("--time", type=float, help="snapshot time (nearest is taken; default: last)")
    p.add_argument("--h", type=float, help="MLS smoothing length (default: detected mean spacing)")
    p.add_argument("--fit", choices=FITS, default="quadratic",
                   help="MLS basis: quadratic (default, exact for quadratic fields), linear or cubic")
    p.add_argument("--png", type=Path, help="write the two-panel profile figure here")
    p.add_argument("--table", type=Path, help="write the error table as Markdown here")
    p.add_argument("--json", type=Path, help="write every sampled value and error here")
    p.add_argument("--label", default="", help="name of this run in the table and the figure legend")
    args = p.parse_args(argv)

    xmf = args.output_dir / "gfdmix.xmf"
    entries = xdmf_reader.read_series(xmf)
    entry = xdmf_reader.last_entry(entries) if args.time is None else xdmf_reader.entry_at(entries, args.time)
    record = compare(xdmf_reader.load_snapshot(xmf, entry), args.re, args.h, args.fit)
    record.update(label=args.label, xmf=str(xmf))
    print_table(record)
    if args.table:
        write_markdown(record, args.table)
    if args.json:
        args.json.write_text(json.dumps(record, indent=1) + "\n")
    if args.png:
        write_png(record, args.png)
    return 0


if __name__ == "__main__":
    sys.exit(main())
