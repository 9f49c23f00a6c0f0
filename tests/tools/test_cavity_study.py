#!/usr/bin/python3
"""Self-test of the table and the observed orders of tools/cavity_study.py, with no solver run.

Synthetic rows whose errors follow e = C dx^p exactly (p = 2 at Re = 1000 against Botella, p = 1 at
Re = 100 against Ghia) are written as the study writes them; the orders in the table must be p, and
reading the table back (as --compare does) must return the errors and wall times to the printed digits.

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
    for f in failures:
        print("FAIL:", f)
    print("cavity_study table checks:", "failed" if failures else "passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
