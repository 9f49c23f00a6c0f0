#!/usr/bin/python3
"""Self-test of tools/lattice_noise.py, no solver run needed.

On the 40 x 40 lattice, u = sin(pi x) sin(pi y) has a four-neighbour residual of exactly
(1 - cos(pi dx)) u at every interior node, and the alternating field (-1)^(i+j) one of 2 (-1)^(i+j);
the tool's ratio must return those, and the lattice check must refuse a cloud that is not the lattice.

Run: /usr/bin/python3 tests/tools/test_lattice_noise.py   (exit status 1 if any check fails)
"""
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.dont_write_bytecode = True
sys.path.insert(0, str(ROOT / "tools"))
import lattice_noise  # noqa: E402


def main():
    dx, n = 0.025, 40
    g = (np.arange(n) + 0.5) * dx
    x = np.array([(a, b) for b in g for a in g])
    rng = np.random.default_rng(3)
    order = rng.permutation(len(x))  # the particles come in any order
    smooth = np.sin(np.pi * x[:, 0]) * np.sin(np.pi * x[:, 1])
    u = np.stack([smooth, 0.5 * smooth], axis=1)
    U = u.reshape(n, n, 2).transpose(1, 0, 2)  # U[i, j] at (g[i], g[j])
    want_smooth = (1 - np.cos(np.pi * dx)) * np.sqrt((U[1:-1, 1:-1] ** 2).mean() / (U**2).mean())
    got_smooth = lattice_noise.particle_scale_ratio(lattice_noise.lattice_field(x[order], u[order], dx))
    i, j = np.floor(x[:, 0] / dx).astype(int), np.floor(x[:, 1] / dx).astype(int)
    alt = np.stack([(-1.0) ** (i + j), np.zeros(len(x))], axis=1)
    got_alt = lattice_noise.particle_scale_ratio(lattice_noise.lattice_field(x[order], alt[order], dx))
    failed = 0
    for name, got, want in (("smooth", got_smooth, want_smooth), ("alternating", got_alt, 2.0)):
        ok = abs(got - want) < 1e-12 * max(1, want)
        print(f"{name}: {got:.6e} (want {want:.6e}): {'ok' if ok else 'FAIL'}")
        failed += not ok
    try:
        lattice_noise.lattice_field(x[:-1], u[:-1], dx)
        print("missing particle accepted: FAIL")
        failed += 1
    except ValueError as e:
        print(f"missing particle refused ({e}): ok")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
