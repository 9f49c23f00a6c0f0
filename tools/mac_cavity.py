#!/usr/bin/python3
"""Resolution yardstick: a textbook second-order staggered-grid (MAC) cavity solver.

How close to Ghia (1982) and Botella & Peyret (1998) can a classical second-order scheme get on an
N x N grid, i.e. with the same number of unknowns as gfdmix at dx = 1/N? This script answers that
independently of gfdmix, so the centre-line errors in docs/cavity_results.md can be read against
what the resolution itself allows.

Scheme (Harlow & Welch 1965): u on vertical faces, v on horizontal faces, p at cell centres; central
differences for convection (conservative form) and diffusion; no-slip walls and the moving lid
through ghost values (u_ghost = 2 u_wall - u_inside); explicit Euler for convection and diffusion,
then an exact projection: the 5-point Neumann Poisson problem is solved by a cosine transform, so the
discrete divergence is zero to round-off. Runs to t_end or until the velocity changes by less than
--steady per unit time. Centre lines are interpolated with 4-point Lagrange polynomials through the
grid values and the wall values, and scored with the measure of tools/cavity_centerlines.py.

    tools/mac_cavity.py --re 1000 --n 20 40 80            # prints a table
    tools/mac_cavity.py --re 100 --n 20 40 --md docs/mac_cavity_re100.md
    tools/mac_cavity.py --re 100 --n 80 --compare output/study/re100_dx0.05   # gfdmix against MAC
"""
import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import cavity_centerlines  # noqa: E402  (reference tables and the error measure)


LIDS = ("uniform", "regularised", "ramped")
LID_RAMP = 0.1  # gfdmix's -lid_ramp default


def lid_speed(x, lid, ramp=LID_RAMP):
    """The lid velocity of gfdmix -lid_profile LID (-lid_ramp RAMP for the ramped lid)."""
    if lid == "uniform":
        return np.ones_like(x)
    if lid == "regularised":
        return 16 * x ** 2 * (1 - x) ** 2
    t = np.clip(np.minimum(x, 1 - x) / ramp, 0.0, 1.0)
    return t ** 3 * (10 - 15 * t + 6 * t ** 2)


class MacCavity:
    def __init__(self, n, re, lid="uniform", ramp=LID_RAMP):
        self.n, self.nu, self.h = n, 1.0 / re, 1.0 / n
        self.lid = lid_speed(np.arange(n + 1) * self.h, lid, ramp)  # at the u faces along the lid
        self.u = np.zeros((n + 1, n))  # u[i, j] at (i h, (j + 1/2) h)
        self.v = np.zeros((n, n + 1))  # v[i, j] at ((i + 1/2) h, j h)
        k = np.arange(n)
        # Orthonormal DCT-II basis: columns are the eigenvectors of the 1D Neumann second difference.
        c = np.cos(np.pi * np.outer(k, k + 0.5) / n) * np.sqrt(2.0 / n)
        c[0] /= np.sqrt(2.0)
        self.dct = c
        lam = (2 * np.cos(np.pi * k / n) - 2) / self.h ** 2
        self.eig = lam[:, None] + lam[None, :]
        self.eig[0, 0] = 1.0  # the constant mode: its coefficient is set to zero

    def _ghosted(self):
        """u with ghost rows below/above (lid u = 1), v with ghost columns left/right."""
        u, v = self.u, self.v
        ug = np.empty((u.shape[0], u.shape[1] + 2))
        ug[:, 1:-1] = u
        ug[:, 0] = -u[:, 0]
        ug[:, -1] = 2.0 * self.lid - u[:, -1]
        ug[0, -1] = ug[-1, -1] = -u[0, -1]  # the corner faces lie on the side walls (u = 0 there)
        vg = np.empty((v.shape[0] + 2, v.shape[1]))
        vg[1:-1] = v
        vg[0] = -v[0]
        vg[-1] = -v[-1]
        return ug, vg

    def rates(self):
        """Convection plus diffusion at the interior u and v faces."""
        h, nu = self.h, self.nu
        ug, vg = self._ghosted()
        # u-momentum at interior vertical faces i = 1..n-1.
        uc = 0.5 * (ug[1:, 1:-1] + ug[:-1, 1:-1])          # u at cell centres, n x n
        fxx = uc ** 2
        uy = 0.5 * (ug[1:-1, 1:] + ug[1:-1, :-1])           # u at corners (i = 1..n-1, j = 0..n)
        vx = 0.5 * (self.v[1:, :] + self.v[:-1, :])         # v at corners (i = 1..n-1, j = 0..n)
        fxy = uy * vx
        conv_u = (fxx[1:] - fxx[:-1]) / h + (fxy[:, 1:] - fxy[:, :-1]) / h
        lap_u = (ug[2:, 1:-1] - 2 * ug[1:-1, 1:-1] + ug[:-2, 1:-1]) / h ** 2 + \
                (ug[1:-1, 2:] - 2 * ug[1:-1, 1:-1] + ug[1:-1, :-2]) / h ** 2
        du = nu * lap_u - conv_u
        # v-momentum at interior horizontal faces j = 1..n-1.
        vc = 0.5 * (vg[1:-1, 1:] + vg[1:-1, :-1])           # v at cell centres, n x n
        fyy = vc ** 2
        vxc = 0.5 * (vg[1:, 1:-1] + vg[:-1, 1:-1])          # v at corners (i = 0..n, j = 1..n-1)
        uyc = 0.5 * (ug[:, 2:-1] + ug[:, 1:-2])             # u at corners (i = 0..n, j = 1..n-1)
        fyx = uyc * vxc
        conv_v = (fyy[:, 1:] - fyy[:, :-1]) / h + (fyx[1:] - fyx[:-1]) / h
        lap_v = (vg[2:, 1:-1] - 2 * vg[1:-1, 1:-1] + vg[:-2, 1:-1]) / h ** 2 + \
                (vg[1:-1, 2:] - 2 * vg[1:-1, 1:-1] + vg[1:-1, :-2]) / h ** 2
        dv = nu * lap_v - conv_v
        return du, dv

    def project(self):
        """Makes the face velocities exactly divergence-free (5-point Poisson, Neumann walls)."""
        h = self.h
        div = (self.u[1:] - self.u[:-1]) / h + (self.v[:, 1:] - self.v[:, :-1]) / h
        c = self.dct
        phat = (c @ div @ c.T) / self.eig
        phat[0, 0] = 0.0
        p = c.T @ phat @ c
        self.u[1:-1] -= (p[1:] - p[:-1]) / h
        self.v[:, 1:-1] -= (p[:, 1:] - p[:, :-1]) / h

    def step(self, dt):
        du, dv = self.rates()
        self.u[1:-1] += dt * du
        self.v[:, 1:-1] += dt * dv
        self.project()

    def run(self, t_end, steady):
        # Explicit Euler with central convection needs dt <= 2 nu / |u|^2 and the diffusive limit.
        dt = min(0.5 * self.nu, 0.2 * self.h, 0.2 * self.h ** 2 / self.nu)
        t, last = 0.0, None
        while t < t_end - 1e-12:
            self.step(dt)
            t += dt
            if int(round(t / dt)) % max(1, int(round(1.0 / dt))) == 0:  # once per unit time
                snap = np.concatenate([self.u.ravel(), self.v.ravel()])
                if last is not None and np.abs(snap - last).max() < steady:
                    break
                last = snap
        return t, dt

    def save(self, path, t, dt):
        np.savez(path, u=self.u, v=self.v, nu=self.nu, lid=self.lid, t=t, dt=dt)

    def load(self, path):
        d = np.load(path)
        if d["u"].shape != self.u.shape or not np.isclose(float(d["nu"]), self.nu) or not np.allclose(d["lid"], self.lid):
            raise SystemExit(f"--load {path}: stored for another N, Re or lid")
        self.u, self.v = d["u"], d["v"]
        return float(d["t"]), float(d["dt"])

    def at(self, points):
        """Bilinear interpolation of (u, v) at points (N x 2) inside the cavity, from the ghosted grids."""
        h, n = self.h, self.n
        ug, vg = self._ghosted()
        out = np.empty((len(points), 2))
        # u lives at (i h, (j - 1/2) h) in ug's indexing (j = 0 is the ghost row below), v at ((i - 1/2) h, j h).
        for c, (grid, ox, oy) in enumerate(((ug, 0.0, -0.5), (vg, -0.5, 0.0))):
            fx = np.clip(points[:, 0] / h - ox, 0, grid.shape[0] - 1 - 1e-9)
            fy = np.clip(points[:, 1] / h - oy, 0, grid.shape[1] - 1 - 1e-9)
            i, j = fx.astype(int), fy.astype(int)
            a, b = fx - i, fy - j
            out[:, c] = ((1 - a) * (1 - b) * grid[i, j] + a * (1 - b) * grid[i + 1, j] +
                         (1 - a) * b * grid[i, j + 1] + a * b * grid[i + 1, j + 1])
        return out

    def u_line(self):
        """u on x = 0.5 (a face line for even n) at the cell-centre heights, with the wall values."""
        y = np.concatenate([[0.0], (np.arange(self.n) + 0.5) * self.h, [1.0]])
        return y, np.concatenate([[0.0], self.u[self.n // 2], [self.lid[self.n // 2]]])

    def v_line(self):
        x = np.concatenate([[0.0], (np.arange(self.n) + 0.5) * self.h, [1.0]])
        return x, np.concatenate([[0.0], self.v[:, self.n // 2], [0.0]])


def lagrange4(nodes, values, targets):
    """Cubic Lagrange interpolation through the four nodes around each target."""
    out = np.empty(len(targets))
    for m, t in enumerate(targets):
        k = int(np.clip(np.searchsorted(nodes, t) - 2, 0, len(nodes) - 4))
        xs, fs = nodes[k:k + 4], values[k:k + 4]
        w = [np.prod([(t - xs[b]) / (xs[a] - xs[b]) for b in range(4) if b != a]) for a in range(4)]
        out[m] = np.dot(w, fs)
    return out


def score(solver, re):
    rows = {}
    lines = {"u": solver.u_line(), "v": solver.v_line()}
    for name, ref in cavity_centerlines.load_references(re).items():
        errs = {}
        for line, (coords, values) in ((k, ref[k]) for k in ("u", "v")):
            nodes, vals = lines[line]
            errs[line] = cavity_centerlines.line_errors(lagrange4(nodes, vals, coords), values)["max"]
        rows[ref["short"]] = errs
    return rows


def against(solver, finest, re):
    """Max |solver - finest| / range(finest) at the 17 Ghia points of each centre line."""
    ghia = cavity_centerlines.load_references(re)["ghia1982"]
    errs = {}
    for line, get in (("u", MacCavity.u_line), ("v", MacCavity.v_line)):
        coords = np.asarray(ghia[line][0])
        m = lagrange4(*get(finest), coords)
        errs[line] = np.abs(lagrange4(*get(solver), coords) - m).max() / (m.max() - m.min())
    return errs


def compare_run(solver, re, output_dir, own_range=False, time=None):
    """Largest |gfdmix - MAC| at the Ghia points of each line, normalised by the range of Ghia's line
    (or of the MAC line itself with own_range, for the regularised lid, which has no published table)."""
    import xdmf_reader
    xmf = Path(output_dir) / "gfdmix.xmf"
    series = xdmf_reader.read_series(xmf)
    entry = xdmf_reader.last_entry(series) if time is None else xdmf_reader.entry_at(series, time)
    snapshot = xdmf_reader.load_snapshot(xmf, entry)
    record = cavity_centerlines.compare(snapshot, re)
    # The reconstruction floor: the MAC field put on this run's fluid particles, sampled the same way.
    fluid = snapshot.attributes["kind"].ravel() == 0
    velocity = np.array(snapshot.attributes["velocity"], dtype=float)
    velocity[fluid, :2] = solver.at(np.clip(snapshot.position[fluid, :2], 0.0, 1.0))
    snapshot.attributes["velocity"] = velocity
    floor = cavity_centerlines.compare(snapshot, re)["references"]["ghia1982"]["lines"]
    lines = record["references"]["ghia1982"]["lines"]
    mac = {"u": solver.u_line(), "v": solver.v_line()}
    for line in ("u", "v"):
        coords, ref = np.asarray(lines[line]["coordinate"]), np.asarray(lines[line]["reference"])
        m = lagrange4(*mac[line], coords)
        diff = np.asarray(lines[line]["sampled"]) - m
        rng, name = (m.max() - m.min(), "MAC") if own_range else (ref.max() - ref.min(), "Ghia")
        fl = np.abs(np.asarray(floor[line]["sampled"]) - m).max() / rng
        print(f"{output_dir} (t = {record['time']:g}) {line}-line: max |gfdmix - MAC N = {solver.n}| / range({name}) = "
              f"{100 * np.abs(diff).max() / rng:.2f} % (reconstruction floor {100 * fl:.2f} %)")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--re", type=int, default=1000, choices=(100, 1000))
    p.add_argument("--n", type=int, nargs="+", default=[20, 40, 80], help="cells per side (even)")
    p.add_argument("--t_end", type=float, default=200.0)
    p.add_argument("--steady", type=float, default=1e-7, help="stop when max |du| per unit time is below this")
    p.add_argument("--lid", choices=LIDS, default="uniform",
                   help="lid velocity: 1, 16 x^2 (1 - x)^2 or 1 with C2 ramps at the ends (gfdmix -lid_profile); the "
                        "smooth lids have no published table, so each N is scored against the finest N instead")
    p.add_argument("--lid_ramp", type=float, default=LID_RAMP, help="ramp width of --lid ramped (gfdmix -lid_ramp)")
    p.add_argument("--md", type=Path, help="write the table as Markdown here")
    p.add_argument("--compare", nargs="*", default=[], help="gfdmix output folders to compare with the last (finest) MAC solution")
    p.add_argument("--time", type=float, help="with --compare: the gfdmix snapshot nearest this time (default: the last)")
    p.add_argument("--save", type=Path, help="store the finest solution here (.npz), for --load")
    p.add_argument("--load", type=Path, help="take the finest solution from a --save file instead of running it")
    a = p.parse_args(argv)
    refs = ("Ghia", "Botella") if a.re == 1000 else ("Ghia",)
    smooth = a.lid != "uniform"
    if smooth:
        refs = (f"MAC N = {max(a.n)}",)
    out = [f"MAC staggered grid, second-order central, Re = {a.re}, {a.lid} lid: centre-line max error / range of the reference",
           "", "| N (dx = 1/N) | t reached | dt | wall [s] | " + " | ".join(f"{r} u | {r} v" for r in refs) + " |"]
    out.append("|" + "---|" * (4 + 2 * len(refs)))
    solved = []
    for n in sorted(a.n):
        if n % 2:
            raise SystemExit(f"--n {n}: the centre lines must be grid lines, so N must be even")
        s = MacCavity(n, a.re, a.lid, a.lid_ramp)
        start = time.time()
        if a.load and n == max(a.n):
            t, dt = s.load(a.load)
        else:
            t, dt = s.run(a.t_end, a.steady)
        solved.append((s, t, dt, time.time() - start))
    if a.save:
        solved[-1][0].save(a.save, solved[-1][1], solved[-1][2])
    finest = solved[-1][0]
    for s, t, dt, wall in solved:
        if smooth:
            res = {"finest": against(s, finest, a.re)}
        else:
            res = score(s, a.re)
        cells = []
        for short, errs in res.items():
            cells += [f"{100 * errs['u']:.2f} %", f"{100 * errs['v']:.2f} %"]
        out.append(f"| {s.n} ({1.0 / s.n:g}) | {t:.1f} | {dt:.2e} | {wall:.0f} | " + " | ".join(cells) + " |")
        print(out[-1], flush=True)
    for d in a.compare:
        compare_run(finest, a.re, d, own_range=smooth, time=a.time)
    text = "\n".join(out) + "\n"
    if a.md:
        a.md.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
