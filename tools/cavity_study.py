#!/usr/bin/python3
"""Cavity verification study: runs the single-phase cavities at several spacings, compares each final
state with Ghia (1982) and, at Re = 1000, Botella & Peyret (1998), and writes a Markdown table and two
PNG plots (error against spacing, error against wall time) into docs/.

    tools/cavity_study.py                       # all cases, 2 ranks, results into docs/
    tools/cavity_study.py --cases 100:0.05:30   # Re:dx:t_end[:solver options], comma separated
    tools/cavity_study.py --reuse               # re-analyse finished runs without running them again
    tools/cavity_study.py --reuse --resume      # also continue unfinished runs from their newest snapshot
    tools/cavity_study.py --name hybrid -- -ppe_wall_rhs hybrid   # a variant: own runs and docs files
    tools/cavity_study.py --name filtered --keep --cases 1000:0.05:60   # re-run one case, keep the table's other rows

Each run's log is kept beside its output; the wall time is the solver's own "Run finished" line. A run
continued with -restart (--resume, e.g. after a wall-time limit) appends to its log, and its wall time
is the sum over the segments ("Run failed" gives a failed segment's time; for a killed one the last
progress line counts, so the steps after it are missing from the sum).
"""
import argparse
import math
import os
import platform
import re as regex
import subprocess
import sys
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

sys.path.insert(0, str(Path(__file__).resolve().parent))
import cavity_centerlines  # noqa: E402
import xdmf_reader  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
# At dx = 0.0125 BiCGStab + Jacobi needs about 850 iterations per step and breaks down often; GAMG
# needs about 35 and is 2.4 times faster per step (docs/cavity_results.md).
DEFAULT_CASES = "100:0.05:30,100:0.025:30,1000:0.05:60,1000:0.025:60,1000:0.0125:60:-ppe_pc_type gamg"
FINISHED = regex.compile(r"Run finished: (.*) at step (\d+), t = ([0-9.e+-]+), wall time ([0-9.]+) s")
STEP = regex.compile(r"^step +(\d+) .* ppe +(\d+) it")
WALL = regex.compile(r"\| wall ([0-9.]+) s eta")
FAILED = regex.compile(r"^Run failed: wall time ([0-9.]+) s", regex.M)
RESTART = regex.compile(r"^Restart from ", regex.M)


def wall_time(log):
    """Solver wall time summed over the segments of a log that restarts continued."""
    total = 0.0
    for segment in RESTART.split(log):
        done, failed, walls = FINISHED.search(segment), FAILED.search(segment), WALL.findall(segment)
        if done or failed:
            total += float(done.group(4)) if done else float(failed.group(1))
        else:  # killed (a wall-time limit): the last progress line
            total += float(walls[-1]) if walls else 0.0
    return total


def parse_cases(text):
    cases = []
    for item in text.split(","):
        re_, dx, t_end, *opts = item.split(":", 3)
        cases.append((int(re_), float(dx), float(t_end), opts[0].split() if opts else []))
    return cases


def run_case(exe, re_, dx, t_end, ranks, out_root, extra, reuse, resume):
    """Runs one case unless a finished log exists and reuse is set, or continues an unfinished one from its
    newest snapshot when resume is set; returns (output folder, log text)."""
    name = f"re{re_}_dx{dx:g}"
    out = out_root / name
    log = out_root / f"{name}.log"
    finished = log.exists() and FINISHED.search(log.read_text())
    if not (reuse and finished):
        out_root.mkdir(parents=True, exist_ok=True)
        cmd = ["mpirun", "-n", str(ranks), str(exe), "-options_file",
               str(ROOT / "cases" / f"cavity_single_re{re_}.opts"), "-dx", f"{dx:g}", "-t_end", f"{t_end:g}",
               "-output_dir", str(out), "-monitor_interval", "500"] + extra
        append = resume and not finished and log.exists() and (out / "gfdmix.xmf").exists()
        if append:
            cmd += ["-restart", str(out)]
        env = dict(os.environ)
        if os.geteuid() == 0:
            env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        print("running:", " ".join(cmd), flush=True)
        with open(log, "a" if append else "w") as f:
            subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, env=env, check=False)
    return out, log.read_text()


def main_reference(re_):
    """The reference convergence is judged against: Botella & Peyret at Re = 1000, else Ghia."""
    return "Botella" if re_ == 1000 else "Ghia"


def summarise(re_, dx, out, log):
    """Errors of the final snapshot plus run statistics from the log."""
    done = FINISHED.search(log)
    row = {"re": re_, "dx": dx, "finished": bool(done)}
    if done:
        row.update(steps=int(done.group(2)), t=float(done.group(3)), wall=wall_time(log))
    its = [int(m.group(2)) for m in (STEP.match(line) for line in log.splitlines()) if m]
    row["ppe_its"] = sum(its) / len(its) if its else float("nan")
    xmf = out / "gfdmix.xmf"
    entries = xdmf_reader.read_series(xmf)
    # The flow at Re = 1000 still fluctuates: the spread of the headline error over the snapshots of
    # the last quarter of the run says how much one snapshot can be trusted. The last one is scored.
    latest = xdmf_reader.last_entry(entries).time
    recent = sorted((e for e in entries if e.time >= 0.75 * latest), key=lambda e: e.time)
    main = main_reference(re_).lower()
    spread = []
    for e in recent:
        record = cavity_centerlines.compare(xdmf_reader.load_snapshot(xmf, e), re_)
        spread.append(max(ref["worst_max"] for name, ref in record["references"].items() if name.startswith(main)))
    row["t_compared"] = record["time"]
    row["spread"] = (main.capitalize(), min(spread), sum(spread) / len(spread), max(spread), recent[0].time, len(spread))
    for name, ref in record["references"].items():
        short = "Ghia" if name.startswith("ghia") else "Botella"
        row[short] = {line: (v["max"], v["rms"]) for line, v in ref["lines"].items()}
    return row


def spread(r):
    ref, lo, mean, hi, t0, n = r["spread"]
    return f"{ref}: {100 * lo:.1f} / {100 * mean:.1f} / {100 * hi:.1f} % ({n} snapshots, t >= {t0:.4g})"


def write_table(rows, path, command, ranks, kept=()):
    """kept: (table line, parsed row, command that made it) of rows carried over from an earlier table."""
    lines = ["# Single-phase cavity: errors against the references", "",
             f"Regenerate: `{command}` ({ranks} ranks). Machine: {platform.node()}, {os.cpu_count()} cores, "
             f"{platform.platform()}.", ""]
    origins = sorted({c for _, _, c in kept})
    for k, old in enumerate(origins, 1):
        lines += [f"Rows marked (kept {k}) are from an earlier run of this study, made by `{old}`; a run of the "
                  "command above does not repeat them.", ""]
    lines += [
             "Errors are max |u - u_ref| / range(u_ref) over the reference points of each centre line (RMS in "
             "brackets), from a quadratic MLS reconstruction (tools/cavity_centerlines.py).", "",
             "The last column is the larger of the two lines' max error against the main reference (Botella at "
             "Re = 1000, Ghia at Re = 100) over every snapshot of the last quarter of the run: min / mean / max.", "",
             "| Re | dx | options | t | steps | wall [s] | PPE it/step | Ghia u | Ghia v | Botella u | Botella v | last quarter |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    table = []  # (Re, -dx, line): rows of this run and kept ones, in one order
    for r in rows:
        def cell(ref, line):
            if ref not in r:
                return "-"
            mx, rms = r[ref][line]
            return f"{100 * mx:.2f} % ({100 * rms:.2f} %)"
        status = "" if r["finished"] else " (stopped)"
        table.append((r["re"], -r["dx"], f"| {r['re']} | {r['dx']:g} | {r['options'] or '-'} | {r['t_compared']:g}{status} | {r.get('steps', '-')} | "
                      f"{r.get('wall', float('nan')):.0f} | {r['ppe_its']:.0f} | {cell('Ghia', 'u')} | {cell('Ghia', 'v')} | "
                      f"{cell('Botella', 'u')} | {cell('Botella', 'v')} | {spread(r)} |"))
    for line, r, origin in kept:
        cells = line.strip().strip("|").split("|")
        cells[2] = f" {r['options'] or '-'} (kept {origins.index(origin) + 1}) "
        table.append((r["re"], -r["dx"], "|" + "|".join(cells) + "|"))
    lines += [line for *_, line in sorted(table, key=lambda e: e[:2])]
    rows = list(rows) + [r for _, r, _ in kept]
    lines += ["", "Observed order between successive spacings, from the larger line's max error against the main "
              "reference (final snapshot): log(e1 / e2) / log(dx1 / dx2).", "",
              "| Re | dx1 -> dx2 | e1 | e2 | order |", "|---|---|---|---|---|"]
    for re_ in sorted({r["re"] for r in rows}):
        ref = main_reference(re_)
        pts = sorted(((r["dx"], max(r[ref]["u"][0], r[ref]["v"][0])) for r in rows if r["re"] == re_ and ref in r), reverse=True)
        for (d1, e1), (d2, e2) in zip(pts, pts[1:]):
            lines.append(f"| {re_} ({ref}) | {d1:g} -> {d2:g} | {100 * e1:.2f} % | {100 * e2:.2f} % | "
                         f"{math.log(e1 / e2) / math.log(d1 / d2):.2f} |")
    path.write_text("\n".join(lines) + "\n")


def read_table(path, with_lines=False):
    """The rows of a table write_table wrote, with what plot needs (Re, dx, wall time, max errors); with
    with_lines, (line, row, command that made the row) triples."""
    rows = []
    text = path.read_text()
    made_by = regex.search(r"^Regenerate: `([^`]*)`", text, regex.M).group(1)
    origins = dict(regex.findall(r"^Rows marked \(kept (\d+)\) .* made by `([^`]*)`", text, regex.M))
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 12 or not cells[0].isdigit():
            continue
        marker = regex.search(r"\s*\(kept (\d+)\)$", cells[2])
        options = cells[2][:marker.start()] if marker else cells[2]
        row = {"re": int(cells[0]), "dx": float(cells[1]), "wall": float(cells[5]), "options": "" if options == "-" else options}
        spread_cell = regex.match(r"(\w+): ([0-9.]+) / ([0-9.]+) / ([0-9.]+) %", cells[11])
        if spread_cell:
            ref, lo, mean, hi = spread_cell.group(1), *(float(spread_cell.group(g)) / 100 for g in (2, 3, 4))
            row["spread"] = (ref, lo, mean, hi, None, None)
        for ref, col in (("Ghia", 7), ("Botella", 9)):
            if cells[col] != "-":
                row[ref] = {line: (float(cells[col + k].split()[0]) / 100, float(cells[col + k].split()[2].strip("(")) / 100)
                            for k, line in enumerate("uv")}
        rows.append((line, row, origins[marker.group(1)] if marker else made_by) if with_lines else row)
    return rows


# The verification targets (docs/cavity_results.md, "Where it stands"): (Re, reference, dx) -> larger
# line's max error [%].
TARGETS = {(100, "Ghia", 0.05): 2.0, (1000, "Ghia", 0.05): 2.5, (1000, "Botella", 0.05): 3.0,
           (1000, "Botella", 0.025): 1.5, (1000, "Botella", 0.0125): 0.75}


def plot_series(ax, sel, key, ref, colour, solid, label):
    """One study's larger-line error against key for one (Re, reference), with its last-quarter bars."""
    xs = [r[key] for r in sel]
    ys = [100 * max(r[ref]["u"][0], r[ref]["v"][0]) for r in sel]
    ax.loglog(xs, ys, marker="o" if ref == "Ghia" else "x", color=colour, linestyle="-" if solid else "--", label=label)
    for x, r in zip(xs, sel):
        if r.get("spread") and r["spread"][0] == ref:
            ax.plot([x, x], [100 * r["spread"][1], 100 * r["spread"][3]], color=colour, alpha=0.5, linewidth=3)


def plot_targets(ax, re_, ref, colour):
    tx = [(d, t) for (tr, tref, d), t in TARGETS.items() if tr == re_ and tref == ref]
    if tx:
        ax.plot(*zip(*tx), linestyle="none", marker="*", markersize=11, color=colour, markeredgecolor="k",
                label=f"target, Re = {re_} vs {ref}")


def plot(studies, png_dx, png_wall):
    """studies: (label, rows) pairs; the first is this study (solid), the others are overlaid dashed.
    One colour per Reynolds number and reference; the bars span the last quarter of each run."""
    colours = {}
    for png, key, label in ((png_dx, "dx", "particle spacing dx"), (png_wall, "wall", "wall time [s]")):
        fig, ax = plt.subplots(figsize=(6.5, 5))
        for k, (name, rows) in enumerate(studies):
            tag = f" ({name})" if len(studies) > 1 else ""
            for re_ in sorted({r["re"] for r in rows}):
                for ref in ("Ghia", "Botella"):
                    sel = sorted((r for r in rows if r["re"] == re_ and ref in r and key in r), key=lambda r: r[key])
                    if not sel:
                        continue
                    colour = colours.setdefault((re_, ref), f"C{len(colours)}")
                    plot_series(ax, sel, key, ref, colour, k == 0, f"Re = {re_} vs {ref}{tag}")
                    if key == "dx" and k == 0:
                        plot_targets(ax, re_, ref, colour)
        ax.set_xlabel(label)
        ax.set_ylabel("larger centre-line max error [% of range]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(png, dpi=120)
        plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--cases", default=DEFAULT_CASES, help="Re:dx:t_end[:solver options], comma separated")
    p.add_argument("--ranks", type=int, default=2)
    p.add_argument("--out", type=Path, default=ROOT / "output" / "study")
    p.add_argument("--name", default="", help="variant name: runs go to OUT/NAME, results to docs/*_NAME.*")
    p.add_argument("--docs", type=Path, default=ROOT / "docs")
    p.add_argument("--exe", type=Path, default=ROOT / "build" / "gfdmix", help="solver binary")
    p.add_argument("--reuse", action="store_true", help="analyse finished runs again without re-running them")
    p.add_argument("--resume", action="store_true", help="continue unfinished runs from their newest snapshot (-restart)")
    p.add_argument("--compare", nargs="*", default=[], metavar="NAME",
                   help="overlay the plots with other studies' tables (docs/cavity_study[_NAME].md; 'default' for no name)")
    p.add_argument("--keep", action="store_true",
                   help="keep the rows of this study's existing table for the (Re, dx) pairs this run does not have")
    p.add_argument("extra", nargs="*", help="further solver options, after --")
    args = p.parse_args(argv)
    out_root = args.out / args.name if args.name else args.out
    suffix = f"_{args.name}" if args.name else ""
    rows = []
    for re_, dx, t_end, opts in parse_cases(args.cases):
        out, log = run_case(args.exe, re_, dx, t_end, args.ranks, out_root, opts + args.extra, args.reuse, args.resume)
        rows.append(summarise(re_, dx, out, log))
        rows[-1]["options"] = " ".join(opts + args.extra)
        print(rows[-1], flush=True)
    command = "tools/cavity_study.py " + " ".join(argv if argv is not None else sys.argv[1:])
    table = args.docs / f"cavity_study{suffix}.md"
    have = {(r["re"], r["dx"]) for r in rows}
    kept = [k for k in read_table(table, with_lines=True) if (k[1]["re"], k[1]["dx"]) not in have] if args.keep and table.exists() else []
    write_table(rows, table, command.strip(), args.ranks, kept)
    studies = [(args.name or "default", rows + [r for _, r, _ in kept])]
    for other in args.compare:
        studies.append((other, read_table(args.docs / ("cavity_study.md" if other == "default" else f"cavity_study_{other}.md"))))
    plot(studies, args.docs / f"cavity_error_vs_dx{suffix}.png", args.docs / f"cavity_error_vs_walltime{suffix}.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
