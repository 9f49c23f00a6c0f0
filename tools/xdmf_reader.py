"""Read gfdmix's XDMF snapshot series (`<output_dir>/gfdmix.xmf`) without ParaView.

The series is parsed the way ParaView reads it: the XML is the index and the HDF5 files hold the data,
so post-processing follows the same references a user's ParaView session does and checks the series file
the solver writes, not the HDF5 files behind its back. Expected layout (XDMF 3):

    Domain / Grid[GridType=Collection, CollectionType=Temporal]
        / Grid[GridType=Uniform]  with  Time[@Value], Topology[Polyvertex],
          Geometry[GeometryType=XYZ|XY] / DataItem,  Attribute[@Name] / DataItem

Each DataItem is either Format="HDF" with text "file.h5:/dataset" (file relative to the .xmf's folder)
or Format="XML" with inline numbers.

    entries = read_series("out/gfdmix.xmf")      # [(time, grid element), ...] sorted by time
    snap = load_snapshot("out/gfdmix.xmf", last_entry(entries))
    snap.position, snap.attributes["velocity"], snap.attributes["kind"]
"""
from dataclasses import dataclass
from pathlib import Path
import xml.etree.ElementTree as ET

import h5py
import numpy as np


@dataclass
class Entry:
    """One time level of the series: its time and the Uniform grid that describes it."""
    time: float
    grid: ET.Element


@dataclass
class Snapshot:
    time: float
    position: np.ndarray            # N x 3 (z = 0 in 2D)
    attributes: dict                # name -> array with N rows


def _uniform_grids(grid):
    """The Uniform grids under a grid element; a single Uniform grid is a series of one."""
    if grid.get("GridType", "Uniform") == "Uniform":
        return [grid]
    if grid.get("CollectionType") != "Temporal":
        raise ValueError(f"unsupported grid collection {grid.get('CollectionType')!r}: expected Temporal")
    return [g for child in grid.findall("Grid") for g in _uniform_grids(child)]


def read_series(xmf_path):
    """All (time, grid) entries of the series, sorted by time."""
    root = ET.parse(xmf_path).getroot()
    domain = root.find("Domain")
    if domain is None:
        raise ValueError(f"{xmf_path}: no Domain element")
    entries = []
    for top in domain.findall("Grid"):
        for grid in _uniform_grids(top):
            time = grid.find("Time")
            if time is None or time.get("Value") is None:
                raise ValueError(f"{xmf_path}: grid {grid.get('Name')!r} has no <Time Value=...>")
            entries.append(Entry(float(time.get("Value")), grid))
    if not entries:
        raise ValueError(f"{xmf_path}: no grids")
    return sorted(entries, key=lambda e: e.time)


def last_entry(entries):
    """The latest time level (the steady state of a cavity run)."""
    return max(entries, key=lambda e: e.time)


def entry_at(entries, time):
    """The time level nearest to `time`; callers report the time they actually got."""
    return min(entries, key=lambda e: abs(e.time - time))


def load_data_item(item, base_dir):
    """The array a DataItem describes, shaped by its Dimensions."""
    dims = tuple(int(d) for d in item.get("Dimensions", "").split())
    fmt = item.get("Format", "XML")
    text = (item.text or "").strip()
    if fmt == "HDF":
        file_name, _, dataset = text.partition(":")
        if not dataset:
            raise ValueError(f"HDF DataItem {text!r} is not of the form file.h5:/dataset")
        with h5py.File(Path(base_dir) / file_name, "r") as f:
            data = f[dataset][()]
    elif fmt == "XML":
        data = np.array(text.split(), dtype=float)
    else:
        raise ValueError(f"unsupported DataItem Format {fmt!r}")
    if dims and data.size != int(np.prod(dims)):
        raise ValueError(f"DataItem {text[:60]!r}: {data.size} values, Dimensions say {dims}")
    return data.reshape(dims) if dims else data


def load_snapshot(xmf_path, entry):
    """Geometry and every attribute of one time level, positions padded to N x 3."""
    base_dir = Path(xmf_path).parent
    geometry = entry.grid.find("Geometry")
    if geometry is None:
        raise ValueError(f"grid at t = {entry.time} has no Geometry")
    kind = geometry.get("GeometryType", geometry.get("Type", "XYZ"))
    if kind not in ("XYZ", "XY"):
        raise ValueError(f"unsupported GeometryType {kind!r}: expected XYZ or XY")
    position = load_data_item(geometry.find("DataItem"), base_dir).reshape(-1, len(kind))
    if kind == "XY":
        position = np.column_stack([position, np.zeros(len(position))])
    attributes = {}
    for attribute in entry.grid.findall("Attribute"):
        data = load_data_item(attribute.find("DataItem"), base_dir)
        if len(data) != len(position):
            raise ValueError(f"attribute {attribute.get('Name')!r} has {len(data)} rows, "
                             f"geometry has {len(position)}")
        attributes[attribute.get("Name")] = data
    return Snapshot(entry.time, position, attributes)
