#!/usr/bin/env python3
"""Reads a cutter run's ParaView output back with an XML parser (docs/cutter.md).

  check_vtk.py DIR

Each .pvd must be a VTK Collection whose every DataSet names an existing file; each .vtu
must be well-formed VTK XML (an UnstructuredGrid with one Piece), and its arrays the ones
docs/cutter.md documents, each with one value (or tuple) per point or cell, decoded from
ascii or inline binary (base64 of a UInt64 byte count, then the little-endian values).
The closing frame's fates must all be documented ones. Exit 1 with every problem found.
"""
import base64
import os
import struct
import sys
import xml.etree.ElementTree as ET

POINT_ARRAYS = {  # name: (type, components), as docs/cutter.md lists them
    "id": ("UInt32", 1), "size_group": ("Int32", 1), "material": ("Int32", 1),
    "radius": ("Float64", 1), "diameter": ("Float64", 1), "ore_diameter_mm": ("Float64", 1),
    "velocity": ("Float64", 3), "speed": ("Float64", 1), "angular_velocity": ("Float64", 3),
    "contact_force_sum_N": ("Float64", 1), "fate": ("Int32", 1), "in_lot": ("Int32", 1),
    "retired": ("Int32", 1),
}
WALL_CELL_ARRAYS = {"wall": ("Int32", 1), "part": ("Int32", 1)}
SIZES = {"Float64": ("d", 8), "Float32": ("f", 4), "Int32": ("i", 4), "UInt32": ("I", 4),
         "Int64": ("q", 8), "UInt8": ("B", 1)}


def values(array, header_type):
    kind = array.get("type")
    text = (array.text or "").strip()
    if array.get("format", "ascii") == "ascii":
        return [float(v) for v in text.split()]
    raw = base64.b64decode(text)
    (nbytes,) = struct.unpack("<Q" if header_type == "UInt64" else "<I", raw[:8 if header_type == "UInt64" else 4])
    body = raw[8 if header_type == "UInt64" else 4:]
    code, size = SIZES[kind]
    if nbytes != len(body) or nbytes % size:
        raise ValueError(f"binary {array.get('Name')}: header says {nbytes} bytes, {len(body)} follow")
    return list(struct.unpack("<" + code * (nbytes // size), body))


def check_vtu(path, documented, section_name, problems):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        problems.append(f"{path}: not well-formed XML: {e}")
        return None
    if root.tag != "VTKFile" or root.get("type") != "UnstructuredGrid":
        problems.append(f"{path}: root is {root.tag} type={root.get('type')}, not VTKFile UnstructuredGrid")
        return None
    pieces = root.findall("./UnstructuredGrid/Piece")
    if len(pieces) != 1:
        problems.append(f"{path}: {len(pieces)} Pieces, not 1")
        return None
    piece, header = pieces[0], root.get("header_type", "UInt32")
    counts = {"PointData": int(piece.get("NumberOfPoints")), "CellData": int(piece.get("NumberOfCells"))}
    found = {}
    for name, expected in documented.items():
        array = piece.find(f"./{section_name}/DataArray[@Name='{name}']")
        if array is None:
            problems.append(f"{path}: {section_name} array {name} is missing")
            continue
        kind, comps = expected
        if array.get("type") != kind or int(array.get("NumberOfComponents", "1")) != comps:
            problems.append(f"{path}: {name} is {array.get('type')} x {array.get('NumberOfComponents', '1')}, not {kind} x {comps}")
        v = values(array, header)
        if len(v) != counts[section_name] * comps:
            problems.append(f"{path}: {name} has {len(v)} values for {counts[section_name]} x {comps}")
        found[name] = v
    points = piece.find("./Points/DataArray")
    if points is None or len(values(points, header)) != 3 * counts["PointData"]:
        problems.append(f"{path}: Points are not 3 per point")
    return found


def series(directory, pvd, problems):
    path = os.path.join(directory, pvd)
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        problems.append(f"{path}: {e}")
        return []
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        problems.append(f"{path}: not a VTK Collection")
    files = [d.get("file") for d in root.findall("./Collection/DataSet")]
    times = [float(d.get("timestep")) for d in root.findall("./Collection/DataSet")]
    if times != sorted(times):
        problems.append(f"{path}: timesteps not in order")
    for f in files:
        if not os.path.exists(os.path.join(directory, f)):
            problems.append(f"{path}: DataSet file {f} does not exist")
    return [os.path.join(directory, f) for f in files]


def main():
    directory = sys.argv[1]
    problems = []
    particles = series(directory, "particles.pvd", problems)
    walls = series(directory, "walls.pvd", problems)
    last = None
    for f in particles:
        last = check_vtu(f, POINT_ARRAYS, "PointData", problems)
    for f in walls:
        check_vtu(f, WALL_CELL_ARRAYS, "CellData", problems)
    if last is not None and "fate" in last:
        bad = sorted({v for v in last["fate"] if v not in (0, 1, 2, 3, 4, 5)})
        if bad:
            problems.append(f"closing frame: fates {bad} are not documented (0 to 5)")
        print(f"check_vtk: {len(particles)} particle and {len(walls)} wall frames; closing frame "
              f"{len(last['fate'])} particles, fates " +
              ", ".join(f"{k}: {sum(1 for v in last['fate'] if v == k)}" for k in range(6)))
    for p in problems:
        print("check_vtk: " + p, file=sys.stderr)
    return 1 if problems or not particles or not walls else 0


if __name__ == "__main__":
    sys.exit(main())
