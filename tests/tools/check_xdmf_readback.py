#!/usr/bin/python3
"""Independent readback of the series written by test_snapshot_io (SnapshotIO.SeriesOfTwoSnapshots2D).

Parses <dir>/gfdmix.xmf the way a visualiser would, follows every DataItem to its HDF5 dataset,
and checks shape, type and every value against the analytic formulas in gid and time, which
are recomputed here (they mirror tests/unit/test_snapshot_io.cpp, not the writer). Also checks
the Time values, N, the file attributes and that no *.tmp file is left behind.

usage: check_xdmf_readback.py DIR [--times 0.5 1.0] [--counts 23 31] [--steps 5 10] [--dim 2]
"""
import argparse
import glob
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np


def expected(name, gid, t, dim):
    """Analytic value of dataset `name` for rows with global ids `gid` at time t."""
    g = gid.astype(np.float64)
    zero = np.zeros_like(g)
    if name == "position":
        a = (0.37, 0.61, 0.83)
        return np.stack([np.fmod(g * a[d], 1.0) if d < dim else zero for d in range(3)], axis=1)
    if name == "velocity":
        return np.stack([t * np.sin(g), t * np.cos(g), t * np.sin(0.5 * g) if dim == 3 else zero], axis=1)
    if name == "pressure":
        return 0.5 * g + t
    if name == "stress":
        return np.stack([g + 0.25 * c for c in range(dim * dim)], axis=1)
    if name == "kind":
        return gid % 3
    if name == "gid":
        return gid
    if name == "connectivity":  # one vertex per row, in file order
        return np.arange(len(gid))
    raise KeyError(f"no formula for dataset {name!r}")


DTYPES = {("Float", "8"): np.dtype("<f8"), ("Int", "4"): np.dtype("<i4"), ("Int", "8"): np.dtype("<i8")}
ATTRIBUTE_TYPES = {1: "Scalar", 3: "Vector", 6: "Tensor6", 9: "Tensor"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--times", type=float, nargs="+", default=[0.5, 1.0])
    ap.add_argument("--counts", type=int, nargs="+", default=[23, 31])
    ap.add_argument("--steps", type=int, nargs="+", default=[5, 10])
    ap.add_argument("--dim", type=int, default=2)
    args = ap.parse_args()
    errors = []

    def check(cond, msg):
        if not cond:
            errors.append(msg)
        return cond

    leftovers = glob.glob(os.path.join(args.dir, "*.tmp"))
    check(not leftovers, f"temporary files left behind: {leftovers}")

    root = ET.parse(os.path.join(args.dir, "gfdmix.xmf")).getroot()
    check(root.tag == "Xdmf" and root.get("Version") == "3.0", "root is not <Xdmf Version=\"3.0\">")
    collection = root.find("Domain/Grid")
    if collection is None:
        sys.exit("FAIL: no Domain/Grid in gfdmix.xmf")
    check(collection.get("GridType") == "Collection" and collection.get("CollectionType") == "Temporal", "top grid is not a Temporal Collection")
    grids = collection.findall("Grid")
    check(len(grids) == len(args.times), f"{len(grids)} grids, expected {len(args.times)}")
    checked_items = 0

    for k, grid in enumerate(grids[: len(args.times)]):
        t, n, step = args.times[k], args.counts[k], args.steps[k]
        where = f"grid {k}"
        check(grid.get("GridType") == "Uniform", f"{where}: not Uniform")
        time = grid.find("Time")
        check(time is not None and float(time.get("Value")) == t, f"{where}: Time {None if time is None else time.get('Value')} != {t}")
        topo = grid.find("Topology")
        check(topo is not None and topo.get("TopologyType") == "Polyvertex", f"{where}: topology is not Polyvertex")
        check(topo is not None and int(topo.get("NumberOfElements")) == n, f"{where}: NumberOfElements != {n}")
        check(topo is not None and topo.get("NodesPerElement") == "1", f"{where}: NodesPerElement != 1")
        check(grid.find("Geometry").get("GeometryType") == "XYZ", f"{where}: geometry is not XYZ")

        # (role, xdmf element owning the DataItem, DataItem) for topology, geometry, every attribute.
        items = [("connectivity", topo, grid.find("Topology/DataItem")), ("position", grid.find("Geometry"), grid.find("Geometry/DataItem"))]
        items += [(a.get("Name"), a, a.find("DataItem")) for a in grid.findall("Attribute")]
        if not check(all(item is not None for _, _, item in items), f"{where}: Topology or Geometry without a DataItem"):
            continue
        check(len(items) == len(list(grid.iter("DataItem"))), f"{where}: DataItems outside Topology/Geometry/Attribute")
        names = sorted(r for r, _, _ in items[2:])
        check(names == ["gid", "kind", "pressure", "stress", "velocity"], f"{where}: attributes {names}")

        files = {item.text.strip().split(":")[0] for _, _, item in items}
        check(files == {f"snapshot_{step:06d}.h5"}, f"{where}: references {files}, expected snapshot_{step:06d}.h5 only")
        h5name = next(iter(files))
        check(not os.path.isabs(h5name), f"{where}: absolute file name {h5name}")
        with h5py.File(os.path.join(args.dir, h5name), "r") as h5:
            check(h5.attrs["time"] == t, f"{h5name}: time attribute {h5.attrs['time']} != {t}")
            check(h5.attrs["step"] == step, f"{h5name}: step attribute {h5.attrs['step']} != {step}")
            check(h5.attrs["dim"] == args.dim, f"{h5name}: dim attribute {h5.attrs['dim']} != {args.dim}")
            check(h5.attrs["num_particles"] == n, f"{h5name}: num_particles {h5.attrs['num_particles']} != {n}")
            gid = h5["gid"][...]
            check(np.array_equal(np.sort(gid), np.arange(n)), f"{h5name}: gids are not 0..{n - 1}")
            referenced = set()
            for role, owner, item in items:
                ref = item.text.strip()
                label = f"{where} {role} -> {ref}"
                checked_items += 1
                path = ref.split(":", 1)[1]
                referenced.add(path.lstrip("/"))
                if not check(item.get("Format") == "HDF" and path in h5, f"{label}: missing dataset"):
                    continue
                data = h5[path][...]
                dims = tuple(int(d) for d in item.get("Dimensions").split())
                check(data.shape == dims, f"{label}: shape {data.shape} != Dimensions {dims}")
                want_type = DTYPES.get((item.get("NumberType"), item.get("Precision")))
                check(data.dtype == want_type, f"{label}: dtype {data.dtype} != {item.get('NumberType')}{item.get('Precision')}")
                if owner.tag == "Attribute":
                    ncomp = 1 if data.ndim == 1 else data.shape[1]
                    want = ATTRIBUTE_TYPES.get(ncomp, "Matrix")
                    check(owner.get("AttributeType") == want, f"{label}: AttributeType {owner.get('AttributeType')} for {ncomp} components")
                    check(owner.get("Center") == "Node", f"{label}: not node-centred")
                exp = expected(role, gid, t, args.dim)
                if data.dtype.kind == "i":
                    ok = np.array_equal(data, exp)
                else:
                    ok = data.shape == exp.shape and np.allclose(data, exp, rtol=1e-14, atol=1e-14)
                check(ok, f"{label}: values differ from the analytic formula")
            # Everything in the file is described by the index, and nothing else (no 'work').
            check(set(h5.keys()) == referenced, f"{h5name}: datasets {sorted(h5.keys())} != referenced {sorted(referenced)}")

    for e in errors:
        print("FAIL:", e)
    if errors:
        return 1
    print(f"OK: {len(grids)} snapshots, {checked_items} DataItems checked against the analytic cloud")
    return 0


if __name__ == "__main__":
    sys.exit(main())
