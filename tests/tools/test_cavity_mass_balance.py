#!/usr/bin/python3
"""Self-test of the region statistics of tools/cavity_mass_balance.py (--rows), no solver run needed.

On the solver's fluid lattice (particles at (i + 1/2) dx, dx = 0.05) a divergence field is made of known
pieces: -2 in the interior, +1 on the lid's first row for 0.3 <= x < 0.5, +5 on the particle next to the
upstream lid end, 0 elsewhere. The statistics must return those pieces exactly; the lid-end particle
must count in its lid band but not in the first-row region, which leaves out 3 dx around each lid end.

Run: /usr/bin/python3 tests/tools/test_cavity_mass_balance.py   (exit status 1 if any check fails)
"""
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.dont_write_bytecode = True
sys.path.insert(0, str(ROOT / "tools"))
import cavity_mass_balance as mb  # noqa: E402

DX = 0.05


def main():
    g = (np.arange(round(1 / DX)) + 0.5) * DX
    x, y = (a.ravel() for a in np.meshgrid(g, g))
    wall_distance = np.minimum.reduce([x, 1 - x, y, 1 - y])
    div = np.zeros_like(x)
    div[wall_distance > 3 * DX] = -2.0
    lid_row = 1 - y <= DX
    div[lid_row & (x >= 0.3) & (x < 0.5)] = 1.0
    corner = np.argmin(np.hypot(x, y - 1))
    div[corner] = 5.0
    stats = {name: (rms, mean, count) for name, rms, mean, count in mb.divergence_by_region(x, y, div, DX)}

    lid_first = stats["first row, lid"]  # 20 lid-row particles, 3 within 3 dx of each lid end
    checks = [
        ("interior rms", stats["interior (> 3 dx from the walls)"][0], 2.0),
        ("interior mean", stats["interior (> 3 dx from the walls)"][1], -2.0),
        ("interior count", stats["interior (> 3 dx from the walls)"][2], 14 * 14),
        ("lid first row mean", lid_first[1], 4.0 / 14),
        ("lid first row count", lid_first[2], 14),
        ("bottom first row rms", stats["first row, bottom"][0], 0.0),
        ("band 0.3-0.5 rms", stats["lid first row, 0.3 <= x < 0.5"][0], 1.0),
        ("band 0.3-0.5 count", stats["lid first row, 0.3 <= x < 0.5"][2], 4),
        ("band 0.0-0.1 mean", stats["lid first row, 0.0 <= x < 0.1"][1], 2.5),
        ("band 0.9-1.0 rms", stats["lid first row, 0.9 <= x < 1.0"][0], 0.0),
    ]
    failed = 0
    for name, got, want in checks:
        ok = abs(got - want) <= 1e-12 * max(1.0, abs(want))
        failed += not ok
        print(f"{'ok  ' if ok else 'FAIL'} {name}: {got:.12g} (expected {want:.12g})")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
