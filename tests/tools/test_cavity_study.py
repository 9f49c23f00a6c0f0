#!/usr/bin/python3
"""Self-test of the table and the observed orders of tools/cavity_study.py, with no solver run.

Synthetic rows whose errors follow e = C dx^p exactly (p = 2 at Re = 1000 against Botella, p = 1 at
Re = 100 against Ghia) are written as the study writes them; the orders in the table must be p, and
reading the table back (as --compare does) must return the errors and wall times to the printed digits.
A table made from part of the rows plus the rest kept from an earlier table (as --keep does) must mark
the kept rows, name the command that made each of them (also when they come from two earlier runs) and
give the same orders.

Run: /usr/bin/python3 tests/tools/test_cavity_study.py   (exit status 1 if any check fails)
"""
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.dont_write_bytecode = True
sys.path.insert(0, str(ROOT / "tools"))
import cavity_study  # noqa: E402


def synthetic_rows():
    rows = []
    for re_, ref, order, scale in ((100, "Ghia", 1, 0.4), (1000, "Botella", 2, 30.0)):
        for dx, wall in ((0.05, 40.0), (0.025, 400.0), (0.0125, 4000.0)):
            e = scale * dx ** order
            lines = {"u": (0.5 * e, 0.2 * e), "v": (e, 0.4 * e)}
            row = {"re": re_, "dx": dx, "finished": True, "steps": 10, "t": 60.0, "wall": wall, "ppe_its": 50.0,
                   "t_compared": 60.0, "options": "", "spread": (ref, e, e, e, 45.0, 4), ref: lines}
            if ref == "Botella":
                row["Ghia"] = lines
            rows.append(row)
    return rows


def check_kept_rows(rows, tmp, expect):
    failures = []
    fine = [r for r in rows if r["dx"] == 0.0125]
    cavity_study.write_table(fine, tmp / "old.md", "tools/cavity_study.py --cases fine", 2)
    kept = cavity_study.read_table(tmp / "old.md", with_lines=True)
    cavity_study.write_table([r for r in rows if r["dx"] != 0.0125], tmp / "new.md", "tools/cavity_study.py --keep", 2, kept)
    text = (tmp / "new.md").read_text()
    orders = [float(line.split("|")[-2]) for line in text.splitlines() if line.startswith("| 1") and "->" in line]
    if len(orders) != 4 or any(abs(a - b) > 0.01 for a, b in zip(orders, expect)):
        failures.append(f"with kept rows: observed orders {orders}, expected {expect}")
    marked = [line for line in text.splitlines() if "(kept 1)" in line and line.startswith("| 1")]
    if len(marked) != len(fine):
        failures.append(f"{len(marked)} rows marked kept, expected {len(fine)}")
    if "made by `tools/cavity_study.py --cases fine`" not in text:
        failures.append("the kept rows' command is not named")
    again = cavity_study.read_table(tmp / "new.md", with_lines=True)
    if sorted(c for _, r, c in again if r["dx"] == 0.0125) != ["tools/cavity_study.py --cases fine"] * len(fine):
        failures.append("keeping the kept rows a second time loses the command that made them")
    # Kept rows from two earlier runs: each must keep its own command.
    again = [k for k in again if k[1]["dx"] != 0.05]
    cavity_study.write_table([r for r in rows if r["dx"] == 0.05], tmp / "third.md", "tools/cavity_study.py --keep --cases coarse", 2, again)
    made = {(r["re"], r["dx"]): c for _, r, c in cavity_study.read_table(tmp / "third.md", with_lines=True)}
    expect_made = {(r["re"], r["dx"]): {0.0125: "tools/cavity_study.py --cases fine", 0.025: "tools/cavity_study.py --keep",
                                        0.05: "tools/cavity_study.py --keep --cases coarse"}[r["dx"]] for r in rows}
    if made != expect_made:
        failures.append(f"rows kept from two earlier runs: commands {made}, expected {expect_made}")
    return failures


def main():
    failures = []
    rows = synthetic_rows()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "table.md"
        cavity_study.write_table(rows, path, "tools/cavity_study.py", 2)
        text = path.read_text()
        orders = [float(line.split("|")[-2]) for line in text.splitlines() if line.startswith("| 1") and "->" in line]
        expect = [1.0, 1.0, 2.0, 2.0]
        if len(orders) != 4 or any(abs(a - b) > 0.01 for a, b in zip(orders, expect)):
            failures.append(f"observed orders {orders}, expected {expect}")
        back = cavity_study.read_table(path)
        if len(back) != len(rows):
            failures.append(f"read {len(back)} rows of {len(rows)}")
        for a, b in zip(rows, back):
            for ref in ("Ghia", "Botella"):
                if (ref in a) != (ref in b):
                    failures.append(f"Re {a['re']} dx {a['dx']}: {ref} present {ref in a} written, {ref in b} read")
                    continue
                for line in ("u", "v") if ref in a else ():
                    for k in (0, 1):
                        if abs(a[ref][line][k] - b[ref][line][k]) > 5e-5:
                            failures.append(f"Re {a['re']} dx {a['dx']} {ref} {line}[{k}]: {b[ref][line][k]} read, {a[ref][line][k]} written")
            if (a["re"], a["dx"]) != (b["re"], b["dx"]) or abs(a["wall"] - b["wall"]) > 0.5:
                failures.append(f"row {a['re']}, {a['dx']}: read {b}")
        failures += check_kept_rows(rows, Path(tmp), expect)
    for f in failures:
        print("FAIL:", f)
    print("cavity_study table checks:", "failed" if failures else "passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
