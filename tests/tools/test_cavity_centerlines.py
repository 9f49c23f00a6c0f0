#!/usr/bin/python3
"""Self-test of tools/xdmf_reader.py and tools/cavity_centerlines.py that needs no solver run.

It writes a synthetic gfdmix output folder (HDF5 snapshots + gfdmix.xmf in the solver's format) holding
a linear velocity field u = A + B y, v = C + D x on a jittered particle lattice, with dummy particles
outside the cavity carrying garbage. Both MLS fits must then reproduce the field exactly at every reference
point, so the reported errors must equal those worked out here by hand from the reference tables.
On the solver's layout (fluid at (i + 1/2) dx jittered by +-20 %, wall particles on the boundary lines at
spacing dx) the quadratic fit must reproduce a quadratic field to 1e-10 at every sample point, the wall
points y = 0, 1 and x = 0, 1 included, the cubic fit a cubic field, and the linear fit a linear one.

Run: /usr/bin/python3 tests/tools/test_cavity_centerlines.py   (exit status 1 if any check fails)
"""
import contextlib
import csv
import io
import json
import math
import subprocess
import sys
import tempfile
import traceback
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.dont_write_bytecode = True                 # leave no __pycache__ in the source tree
sys.path.insert(0, str(ROOT / "tools"))
import cavity_centerlines as cc  # noqa: E402
import interpolation_floor  # noqa: E402
import xdmf_reader  # noqa: E402

DX = 0.05
FIELDS = {1.0: (-0.3, 0.8, 0.25, -0.6), 2.5: (0.1, -0.45, -0.2, 0.35)}   # time -> A, B, C, D
LAST = max(FIELDS)
TOL = 1e-12
QUADRATIC_TOL = 1e-10
# u and v = c0 + c1 x + c2 y + c3 x^2 + c4 x y + c5 y^2
QUADRATIC = {"u": (0.2, -0.7, 0.4, 1.3, -0.9, 2.1), "v": (-0.1, 0.5, -0.8, -1.7, 1.1, 0.6)}
# cubic parts added to QUADRATIC: d0 x^3 + d1 x^2 y + d2 x y^2 + d3 y^3
CUBIC = {"u": (1.9, -0.6, 2.4, -3.1), "v": (-1.2, 0.8, -2.6, 1.5)}


def _cloud(g, seed):
    """Fluid particles on the lattice g x g jittered by +-20 % dx, wall particles on the boundary lines at
    k dx (kind 1), two dummy layers outside (kind 2)."""
    rng = np.random.default_rng(seed)
    n = round(1 / DX)
    fluid = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    fluid += rng.uniform(-0.2 * DX, 0.2 * DX, fluid.shape)
    s = np.arange(n) * DX
    wall = np.concatenate([np.column_stack([s, 0 * s]), np.column_stack([1 + 0 * s, s]),
                           np.column_stack([1 - s, 1 + 0 * s]), np.column_stack([0 * s, 1 - s])])
    e = np.arange(-2, n + 3) * DX
    ring = np.stack(np.meshgrid(e, e), axis=-1).reshape(-1, 2)
    dummy = ring[(ring.min(axis=1) < -1e-9) | (ring.max(axis=1) > 1 + 1e-9)]
    pos = np.concatenate([fluid, wall, dummy])
    kind = np.repeat([0, 1, 2], [len(fluid), len(wall), len(dummy)]).astype(np.int32)
    return np.column_stack([pos, np.zeros(len(pos))]), kind


def cavity_cloud(seed=7):
    """Jittered (+-20 % dx) fluid lattice at i dx, wall particles on the boundary, two dummy layers outside."""
    return _cloud(np.arange(1, round(1 / DX)) * DX, seed)


def staggered_cloud(seed=11):
    """The solver's layout: fluid at ((i + 1/2) dx, (j + 1/2) dx) jittered by +-20 % dx, wall particles on
    the four boundary lines at k dx (kind 1), two dummy layers outside (kind 2)."""
    return _cloud((np.arange(round(1 / DX)) + 0.5) * DX, seed)


def quadratic(c, x, y):
    return c[0] + c[1] * x + c[2] * y + c[3] * x * x + c[4] * x * y + c[5] * y * y


def cubic(line, x, y):
    d = CUBIC[line]
    return quadratic(QUADRATIC[line], x, y) + d[0] * x ** 3 + d[1] * x * x * y + d[2] * x * y * y + d[3] * y ** 3


def field_velocity(pos, kind, field=None):
    """(u, v, 0) of field(line, x, y) (default: the QUADRATIC one); dummies get garbage."""
    x, y = pos[:, 0], pos[:, 1]
    field = field or (lambda line, x, y: quadratic(QUADRATIC[line], x, y))
    vel = np.column_stack([field("u", x, y), field("v", x, y), np.zeros(len(pos))])
    vel[kind == 2] = 1e3
    return vel


def snapshot_of(pos, kind, vel, time=0.0):
    return xdmf_reader.Snapshot(time, pos, {"velocity": vel, "kind": kind})


def sample_points(record):
    """Every sampled point of a compare() record: (line, coordinates on the line, sampled values)."""
    sets = [record["dense"]] + [ref["lines"] for ref in record["references"].values()]
    for lines in sets:
        for line, e in lines.items():
            yield line, np.array(e["coordinate"]), np.array(e["sampled"])


def linear_velocity(pos, kind, coeffs):
    a, b, c, d = coeffs
    vel = np.column_stack([a + b * pos[:, 1], c + d * pos[:, 0], np.zeros(len(pos))])
    vel[kind == 2] = 1e3                       # would spoil the fit if dummies were used
    return vel


def write_output(folder):
    """Snapshots and gfdmix.xmf laid out as the solver writes them."""
    pos, kind = cavity_cloud()
    n = len(pos)
    grids = []
    for step, (time, coeffs) in enumerate(sorted(FIELDS.items()), start=1):
        name = f"snapshot_{100 * step:06d}.h5"
        with h5py.File(folder / name, "w") as f:
            f["position"] = pos
            f["velocity"] = linear_velocity(pos, kind, coeffs)
            f["pressure"] = np.zeros(n)
            f["kind"] = kind
            f["gid"] = np.arange(n, dtype=np.int64)

        def item(dataset, dims, number="Float", precision=8):
            return (f'<DataItem Dimensions="{dims}" NumberType="{number}" Precision="{precision}" '
                    f'Format="HDF">{name}:/{dataset}</DataItem>')
        grids.append(f'''   <Grid Name="step_{100 * step}" GridType="Uniform">
    <Time Value="{time}"/>
    <Topology TopologyType="Polyvertex" NumberOfElements="{n}"/>
    <Geometry GeometryType="XYZ">{item("position", f"{n} 3")}</Geometry>
    <Attribute Name="velocity" AttributeType="Vector" Center="Node">{item("velocity", f"{n} 3")}</Attribute>
    <Attribute Name="pressure" AttributeType="Scalar" Center="Node">{item("pressure", n)}</Attribute>
    <Attribute Name="kind" AttributeType="Scalar" Center="Node">{item("kind", n, "Int", 4)}</Attribute>
    <Attribute Name="gid" AttributeType="Scalar" Center="Node">{item("gid", n, "Int", 8)}</Attribute>
   </Grid>''')
    (folder / "gfdmix.xmf").write_text(
        '<?xml version="1.0" ?>\n<Xdmf Version="3.0">\n <Domain>\n'
        '  <Grid Name="gfdmix" GridType="Collection" CollectionType="Temporal">\n'
        + "\n".join(grids) + "\n  </Grid>\n </Domain>\n</Xdmf>\n")
    return pos, kind


def hand_errors(re, name, line, coeffs):
    """The section-7 error of the exact linear field against one reference table, by plain loops."""
    a, b, c, d = coeffs
    files = {("ghia1982", "u"): f"ghia1982_re{re}_u{'_corrected' if re in (3200, 10000) else ''}.csv",
             ("ghia1982", "v"): f"ghia1982_re{re}_v.csv",
             ("botella1998", "u"): "botella1998_re1000_u.csv", ("botella1998", "v"): "botella1998_re1000_v.csv"}
    with open(ROOT / "cases" / "reference" / files[name, line]) as f:
        rows = [(float(s), float(r)) for s, r in list(csv.reader(f))[1:]]
    ref = [r for _, r in rows]
    span = max(ref) - min(ref)
    diffs = [((a + b * s if line == "u" else c + d * s) - r) / span for s, r in rows]
    return max(abs(x) for x in diffs), math.sqrt(sum(x * x for x in diffs) / len(diffs))


# ---------------------------------------------------------------------------------------------- checks

def test_reader_lists_and_loads(folder):
    entries = xdmf_reader.read_series(folder / "gfdmix.xmf")
    assert [e.time for e in entries] == sorted(FIELDS), [e.time for e in entries]
    assert xdmf_reader.last_entry(entries).time == LAST
    assert xdmf_reader.entry_at(entries, 1.2).time == 1.0
    snap = xdmf_reader.load_snapshot(folder / "gfdmix.xmf", entries[0])
    pos, kind = cavity_cloud()
    assert np.array_equal(snap.position, pos)
    assert np.array_equal(snap.attributes["kind"], kind)
    assert set(snap.attributes) == {"velocity", "pressure", "kind", "gid"}
    assert np.array_equal(snap.attributes["velocity"], linear_velocity(pos, kind, FIELDS[1.0]))


def test_kernel_shape(_):
    w = cc.quintic_kernel(np.array([0.0, 1.0, 2.0, 3.0, 3.5]))
    assert np.allclose(w, [66, 26, 1, 0, 0]), w                # eq. (8) at the knots
    assert np.all(np.diff(cc.quintic_kernel(np.linspace(0, 3, 301))) <= 0)


def test_mls_exact_for_linear_field(folder):
    snap = xdmf_reader.load_snapshot(folder / "gfdmix.xmf",
                                     xdmf_reader.last_entry(xdmf_reader.read_series(folder / "gfdmix.xmf")))
    a, b, c, d = FIELDS[LAST]
    for fit in cc.FITS:
        record = cc.compare(snap, 1000, fit=fit)
        assert record["fit"] == fit and not record["fallbacks"], (fit, record["fallbacks"])
        for line, s, sampled in sample_points(record):
            exact = a + b * s if line == "u" else c + d * s
            worst = np.abs(sampled - exact).max()
            assert worst < TOL, f"{fit} {line}: MLS off by {worst:.2e}"
        assert record["particles_used"] == int(np.isin(snap.attributes["kind"], (0, 1)).sum())


def test_linear_exact_on_solver_layout(_):
    pos, kind = staggered_cloud()
    a, b, c, d = FIELDS[LAST]
    snap = snapshot_of(pos, kind, linear_velocity(pos, kind, FIELDS[LAST]))
    record = cc.compare(snap, 1000, fit="linear")
    assert abs(record["h"] - DX) < 1e-12, record["h"]          # spacing detected from the fluid count
    for line, s, sampled in sample_points(record):
        exact = a + b * s if line == "u" else c + d * s
        worst = np.abs(sampled - exact).max()
        assert worst < TOL, f"{line}: linear MLS off by {worst:.2e}"


def test_quadratic_exact_for_quadratic_field(_):
    """Quadratic MLS is exact to 1e-10 on the jittered solver layout, wall points included; linear is not."""
    pos, kind = staggered_cloud()
    snap = snapshot_of(pos, kind, field_velocity(pos, kind))
    record = cc.compare(snap, 1000, fit="quadratic")
    assert not record["fallbacks"], record["fallbacks"]
    checked_walls = set()
    for line, s, sampled in sample_points(record):
        x, y = (0.5 + 0 * s, s) if line == "u" else (s, 0.5 + 0 * s)
        worst = np.abs(sampled - quadratic(QUADRATIC[line], x, y)).max()
        assert worst < QUADRATIC_TOL, f"{line}: quadratic MLS off by {worst:.2e}"
        checked_walls |= {(line, w) for w in (0.0, 1.0) if np.any(s == w)}
    assert checked_walls == {(l, w) for l in "uv" for w in (0.0, 1.0)}, checked_walls
    worst = 0.0
    for line, s, sampled in sample_points(cc.compare(snap, 1000, fit="linear")):
        x, y = (0.5 + 0 * s, s) if line == "u" else (s, 0.5 + 0 * s)
        worst = max(worst, np.abs(sampled - quadratic(QUADRATIC[line], x, y)).max())
    assert worst > 1e-4, f"linear MLS unexpectedly exact for a quadratic field ({worst:.2e})"


def test_cubic_exact_for_cubic_field(_):
    """Cubic MLS is exact to 1e-9 on the jittered solver layout, wall points included; quadratic is not."""
    pos, kind = staggered_cloud()
    snap = snapshot_of(pos, kind, field_velocity(pos, kind, cubic))
    record = cc.compare(snap, 1000, fit="cubic")
    assert record["fit"] == "cubic" and not record["fallbacks"], record["fallbacks"]
    for line, s, sampled in sample_points(record):
        x, y = (0.5 + 0 * s, s) if line == "u" else (s, 0.5 + 0 * s)
        worst = np.abs(sampled - cubic(line, x, y)).max()
        assert worst < 10 * QUADRATIC_TOL, f"{line}: cubic MLS off by {worst:.2e}"
    worst = 0.0
    for line, s, sampled in sample_points(cc.compare(snap, 1000, fit="quadratic")):
        x, y = (0.5 + 0 * s, s) if line == "u" else (s, 0.5 + 0 * s)
        worst = max(worst, np.abs(sampled - cubic(line, x, y)).max())
    assert worst > 1e-5, f"quadratic MLS unexpectedly exact for a cubic field ({worst:.2e})"


def test_cubic_falls_back_to_quadratic(_):
    """Three parallel rows fix a quadratic in y but not a cubic: the quadratic value is used, reported as such."""
    x = np.linspace(0, 1, 21)
    rows = np.concatenate([np.column_stack([x, 0 * x + y0]) for y0 in (0.0, 0.05, 0.1)])
    f = quadratic(QUADRATIC["u"], rows[:, 0], rows[:, 1])
    value, fallbacks = cc.mls(rows, f, np.array([[0.5, 0.04]]), 0.05, "cubic")
    assert len(fallbacks) == 1 and fallbacks[0][0] == 0 and fallbacks[0][2] == "quadratic", fallbacks
    assert abs(value[0] - quadratic(QUADRATIC["u"], 0.5, 0.04)) < QUADRATIC_TOL, value


def test_singular_fit_is_an_error(_):
    line = np.column_stack([np.linspace(0, 1, 11), np.zeros(11)])         # collinear: no y slope
    try:
        cc.mls_linear(line, np.ones(11), np.array([[0.5, 0.0]]), 0.1)
    except ValueError:
        return
    raise AssertionError("a collinear stencil was accepted")


def test_quadratic_falls_back_to_linear(_):
    """Two parallel rows lie on a degenerate conic: the quadratic moment matrix is singular, the linear
    one is not. The linear value is used, and the point is reported."""
    x = np.linspace(0, 1, 21)
    rows = np.concatenate([np.column_stack([x, 0 * x]), np.column_stack([x, 0.05 + 0 * x])])
    f = 0.3 + 0.7 * rows[:, 0] - 1.1 * rows[:, 1]
    value, fallbacks = cc.mls(rows, f, np.array([[0.5, 0.02]]), 0.05, "quadratic")
    assert len(fallbacks) == 1 and fallbacks[0][0] == 0 and fallbacks[0][2] == "linear", fallbacks
    assert abs(value[0] - (0.3 + 0.35 - 0.022)) < TOL, value


def test_fallback_is_recorded(_):
    """compare() records every fallback point in the JSON record, warns, and the heading says so."""
    y = np.linspace(0, 1, 41)
    cols = np.concatenate([np.column_stack([0.48 + 0 * y, y]), np.column_stack([0.52 + 0 * y, y]),
                           np.column_stack([y, 0.48 + 0 * y]), np.column_stack([y, 0.52 + 0 * y])])
    pos = np.column_stack([cols, np.zeros(len(cols))])
    kind = np.zeros(len(pos), dtype=np.int32)
    stderr = io.StringIO()
    with contextlib.redirect_stderr(stderr):
        record = cc.compare(snapshot_of(pos, kind, linear_velocity(pos, kind, FIELDS[LAST])), 100, h=0.05)
    warnings = stderr.getvalue().splitlines()
    assert len(warnings) == 4 and all(w.startswith("warning: ") for w in warnings), warnings
    assert "ghia1982 u-line" in stderr.getvalue() and "a lower fit used there" in stderr.getvalue()
    fallbacks = record["fallbacks"]
    assert fallbacks and {f["set"] for f in fallbacks} >= {"dense u-line", "ghia1982 u-line"}, fallbacks
    n = sum(e["fallbacks"] for e in record["references"]["ghia1982"]["lines"].values())
    assert n == sum(f["set"].startswith("ghia1982") for f in fallbacks) > 0
    assert f"a lower fit at {len(fallbacks)} singular points" in cc.heading(record), cc.heading(record)
    a, b, c, d = FIELDS[LAST]
    for line, e in record["references"]["ghia1982"]["lines"].items():
        s = np.array(e["coordinate"])
        exact = a + b * s if line == "u" else c + d * s
        assert np.abs(np.array(e["sampled"]) - exact).max() < TOL, line


def test_interpolation_floor_setup(_):
    """tools/interpolation_floor.py: its spline fallback and its particle layout."""
    x = np.array([0.0, 0.1, 0.25, 0.5, 0.6, 0.9, 1.0])
    y = np.sin(3 * x) + x ** 2
    spline = interpolation_floor._numpy_natural_spline(x, y)
    assert np.abs(spline(x) - y).max() < 1e-14
    t = np.linspace(0, 1, 501)
    eps = 1e-5                                            # natural ends: zero second derivative
    for end in (0.0, 1.0):
        s = end + (eps if end == 0 else -eps) * np.array([0, 1, 2])
        assert abs((spline(s[0]) - 2 * spline(s[1]) + spline(s[2])) / eps ** 2) < 1e-3, end
    try:
        from scipy.interpolate import CubicSpline
    except ImportError:
        pass
    else:
        assert np.abs(spline(t) - CubicSpline(x, y, bc_type="natural")(t)).max() < 1e-12
    pos, kind, wall_velocity = interpolation_floor.cavity_layout(DX)
    n = round(1 / DX)
    assert np.count_nonzero(kind == 0) == n * n and np.count_nonzero(kind == 1) == 4 * n
    assert abs(cc.mean_spacing(kind) - DX) < 1e-12
    wall = pos[kind == 1, :2]
    assert np.all((np.abs(wall - 0.5).max(axis=1) - 0.5) == 0)    # every wall particle on the boundary
    moving = wall_velocity[:, 0] == 1
    assert np.all(wall[moving, 1] == 1) and np.count_nonzero(moving) == n - 1   # lid corners at rest
    assert np.all(wall_velocity[:, 1] == 0)


def test_interpolation_floor_on_a_field(folder):
    """--field: a linear field of a "finer run" is carried onto the layout and its lines reproduced
    exactly where the support reaches no wall (the layout's walls carry the cavity's wall velocity)."""
    for time, (a, b, c, d) in FIELDS.items():
        t, h_fine, out = interpolation_floor.field_floor([DX], folder, time)
        assert t == time and abs(h_fine - cc.mean_spacing(cavity_cloud()[1])) < 1e-12
        for line, (coords, diff) in out[DX].items():
            inner = (coords > cc.SUPPORT * DX) & (coords < 1 - cc.SUPPORT * DX)
            assert inner.sum() >= 3 and np.abs(diff[inner]).max() < 1e-10, (time, line)
            assert np.abs(diff).max() > 1e-6, (time, line)        # the walls' values do show
    rows = interpolation_floor.scan_rows(interpolation_floor.h_scan([DX]))
    assert [r[1] for r in rows] == [f"{f:g} dx" for f in interpolation_floor.H_FACTORS]


def test_cli_reports_hand_errors(folder):
    out = folder / "report"
    out.mkdir(exist_ok=True)
    for time, args, fit in ((LAST, [], "quadratic"), (1.0, ["--time", "1.1"], "quadratic"),
                            (LAST, ["--fit", "linear"], "linear"), (LAST, ["--fit", "cubic"], "cubic")):
        cmd = [sys.executable, str(ROOT / "tools" / "cavity_centerlines.py"), str(folder), "--re", "1000",
               "--png", str(out / "c.png"), "--table", str(out / "c.md"), "--json", str(out / "c.json"),
               "--label", "synthetic"] + args
        run = subprocess.run(cmd, capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        record = json.loads((out / "c.json").read_text())
        assert record["time"] == time and record["label"] == "synthetic"
        assert record["fit"] == fit and record["fallbacks"] == [], (record["fit"], fit)
        assert f"{fit} MLS fit" in run.stdout.splitlines()[0], run.stdout.splitlines()[0]
        assert f"{fit} MLS fit" in (out / "c.md").read_text()
        assert set(record["references"]) == {"ghia1982", "botella1998"}
        for name, ref in record["references"].items():
            for line, e in ref["lines"].items():
                want_max, want_rms = hand_errors(1000, name, line, FIELDS[time])
                assert abs(e["max"] - want_max) < TOL, (name, line, e["max"], want_max)
                assert abs(e["rms"] - want_rms) < TOL, (name, line, e["rms"], want_rms)
        assert (out / "c.png").stat().st_size > 10000
        assert "Botella & Peyret 1998" in (out / "c.md").read_text()


def test_other_re_uses_ghia_only(folder):
    snap = xdmf_reader.load_snapshot(folder / "gfdmix.xmf",
                                     xdmf_reader.last_entry(xdmf_reader.read_series(folder / "gfdmix.xmf")))
    for re in (100, 3200, 10000):
        record = cc.compare(snap, re)
        assert set(record["references"]) == {"ghia1982"}
        for line, e in record["references"]["ghia1982"]["lines"].items():
            want_max, want_rms = hand_errors(re, "ghia1982", line, FIELDS[LAST])
            assert abs(e["max"] - want_max) < TOL and abs(e["rms"] - want_rms) < TOL, (re, line)


def test_ghia_against_botella(_):
    """The Re = 1000 reference discrepancy quoted in docs/verification.md, by the tool and by hand."""
    refs = cc.load_references(1000)
    for line in ("u", "v"):
        ghia, botella = refs["ghia1982"][line][1], refs["botella1998"][line][1]
        for what, sampled, reference in (("Botella against Ghia", botella, ghia),
                                         ("Ghia against Botella", ghia, botella)):
            e = cc.line_errors(sampled, reference)
            span = max(reference) - min(reference)
            diffs = [(s - r) / span for s, r in zip(sampled, reference)]
            assert abs(e["max"] - max(map(abs, diffs))) < TOL
            assert abs(e["rms"] - math.sqrt(sum(x * x for x in diffs) / len(diffs))) < TOL
            print(f"    {line}-line, {what}: max {100 * e['max']:.2f} % at "
                  f"{refs['ghia1982'][line][0][e['argmax']]:.4f}, RMS {100 * e['rms']:.2f} %")
    assert 0.020 < cc.line_errors(refs["botella1998"]["v"][1], refs["ghia1982"]["v"][1])["max"] < 0.022


def test_centre_line_extrema(_):
    """psi(0.5, y) = -y^2 (1 - y)^2, so u = -2 y (1 - y)(1 - 2 y); v = sin(2 pi x) / 2 - x / 4."""
    y = np.linspace(0.0, 1.0, cc.DENSE_POINTS)
    u = -2 * y * (1 - y) * (1 - 2 * y)
    v = 0.5 * np.sin(2 * np.pi * y) - 0.25 * y
    got = cc.centre_line_extrema({"u": {"coordinate": y.tolist(), "sampled": u.tolist()},
                                  "v": {"coordinate": y.tolist(), "sampled": v.tolist()}})
    assert abs(got["psi_min_on_x_0.5"] + 1 / 16) < 1e-5, got     # trapezoid on 201 points
    assert abs(got["psi_at_lid"]) < 1e-12, got
    assert abs(got["u_min"] - u.min()) < TOL and abs(got["v_max"] - v.max()) < TOL and abs(got["v_min"] - v.min()) < TOL
    assert abs(u.min() + 1 / (3 * math.sqrt(3))) < 1e-4          # -2 s (1 - s)(1 - 2 s) at s = 1/2 - 1/sqrt(12)


def main():
    tests = [f for n, f in globals().items() if n.startswith("test_")]
    passed = failed = 0
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        write_output(folder)
        for test in tests:
            try:
                test(folder)
                passed += 1
                print(f"PASS {test.__name__}")
            except Exception:
                failed += 1
                print(f"FAIL {test.__name__}\n{traceback.format_exc()}")
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
