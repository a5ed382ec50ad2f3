"""XDMF (v3) description of the particle snapshots so that ParaView opens them.

One ``Grid`` per snapshot inside a temporal ``Collection``; Polyvertex topology over the
particle positions; arrays referenced as ``snapshots.h5:/snapshots/000012/x`` (relative,
so a run folder can be moved). Attribute types follow the XDMF model
(https://www.xdmf.org/index.php/XDMF_Model_and_Format): Scalar for one value per particle,
Vector for 3 components, Tensor6 for the symmetric stress.

Tensor6 component order differs between ParaView's readers: the XDMF3 readers
("Xdmf3ReaderS"/"Xdmf3ReaderT") pass the 6 values through in VTK's symmetric order
XX, YY, ZZ, XY, YZ, XZ, which is our Voigt order; the legacy "XDMF Reader" (XDMF2) expands
them assuming XX, XY, XZ, YY, YZ, ZZ. So every Tensor6 is also exposed as unambiguous scalar
components (``stress_xx`` ...) through HyperSlab views of the same dataset (no extra storage).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from rockblast.io.hdf5 import SnapshotInfo
from rockblast.io.labels import VOIGT


def _number_type(dtype: str) -> tuple[str, str]:
    dt = np.dtype(dtype)
    kind = {"f": "Float", "i": "Int", "u": "UInt"}[dt.kind]
    if dt.kind == "u" and dt.itemsize == 1:
        kind = "UChar"
    elif dt.kind == "i" and dt.itemsize == 1:
        kind = "Char"
    return kind, str(dt.itemsize)


def _hdf_item(parent: ET.Element, h5_name: str, path: str, shape, dtype: str) -> ET.Element:
    number, precision = _number_type(dtype)
    item = ET.SubElement(
        parent,
        "DataItem",
        {
            "Dimensions": " ".join(str(s) for s in shape),
            "NumberType": number,
            "Precision": precision,
            "Format": "HDF",
        },
    )
    item.text = f"{h5_name}:{path}"
    return item


def attribute_type(shape: tuple[int, ...]) -> str:
    """XDMF AttributeType for a per-particle array of this stored shape."""
    if len(shape) == 1:
        return "Scalar"
    ncomp = shape[1]
    return {1: "Scalar", 3: "Vector", 6: "Tensor6", 9: "Tensor"}.get(ncomp, "Matrix")


def _grid(
    collection: ET.Element, info: SnapshotInfo, h5_name: str, mesh_h5: str | None = None
) -> None:
    if info.meshes:  # particles and the element systems at this time, side by side
        collection = ET.SubElement(
            collection,
            "Grid",
            {
                "Name": f"step_{info.index:06d}",
                "GridType": "Collection",
                "CollectionType": "Spatial",
            },
        )
        ET.SubElement(collection, "Time", {"Value": repr(float(info.time))})
        for m in info.meshes:
            _mesh_grid(collection, m, mesh_h5)
    grid = ET.SubElement(
        collection, "Grid", {"Name": f"particles_{info.index:06d}", "GridType": "Uniform"}
    )
    ET.SubElement(grid, "Time", {"Value": repr(float(info.time))})
    ET.SubElement(
        grid,
        "Topology",
        {"TopologyType": "Polyvertex", "NumberOfElements": str(info.n), "NodesPerElement": "1"},
    )
    geo = ET.SubElement(grid, "Geometry", {"GeometryType": "XYZ"})
    xinfo = info.datasets["x"]
    _hdf_item(geo, h5_name, f"{info.group}/x", xinfo.shape, xinfo.dtype)
    for name, ds in info.datasets.items():
        if name == "x":
            continue
        atype = attribute_type(ds.shape)
        attr = ET.SubElement(
            grid, "Attribute", {"Name": name, "AttributeType": atype, "Center": "Node"}
        )
        _hdf_item(attr, h5_name, f"{info.group}/{name}", ds.shape, ds.dtype)
        if atype == "Tensor6":
            for c, comp in enumerate(VOIGT):
                _component(grid, f"{name}_{comp}", c, info, name, ds, h5_name)


def _mesh_grid(parent: ET.Element, m, h5_name: str) -> None:
    """An element system's grid: Quadrilateral or Hexahedron topology over its nodes,
    node fields (velocity …) and cell fields (stress, damage …; a Tensor6 also as its
    scalar components, see the module docstring)."""
    grid = ET.SubElement(parent, "Grid", {"Name": f"{m.name}_{m.index:06d}", "GridType": "Uniform"})
    topo = "Quadrilateral" if m.nen == 4 else "Hexahedron"
    t = ET.SubElement(grid, "Topology", {"TopologyType": topo, "NumberOfElements": str(m.nelem)})
    _hdf_item(t, h5_name, f"{m.group}/conn", (m.nelem, m.nen), "int64")
    geo = ET.SubElement(grid, "Geometry", {"GeometryType": "XYZ"})
    _hdf_item(geo, h5_name, f"{m.group}/x", m.node["x"].shape, m.node["x"].dtype)
    for center, table in (("Node", m.node), ("Cell", m.cell)):
        for name, ds in table.items():
            if name == "x":
                continue
            atype = attribute_type(ds.shape)
            attr = ET.SubElement(
                grid, "Attribute", {"Name": name, "AttributeType": atype, "Center": center}
            )
            _hdf_item(attr, h5_name, f"{m.group}/{name}", ds.shape, ds.dtype)
            if atype == "Tensor6":  # unambiguous components, as for the particles
                for c, comp in enumerate(VOIGT):
                    _component(grid, f"{name}_{comp}", c, m, name, ds, h5_name, center)


def _component(grid, label, column, info, name, ds, h5_name, center="Node") -> None:
    """Scalar view of one column of an (N, k) dataset through an XDMF HyperSlab."""
    n, k = ds.shape
    attr = ET.SubElement(
        grid, "Attribute", {"Name": label, "AttributeType": "Scalar", "Center": center}
    )
    slab = ET.SubElement(
        attr, "DataItem", {"ItemType": "HyperSlab", "Type": "HyperSlab", "Dimensions": f"{n} 1"}
    )
    sel = ET.SubElement(
        slab, "DataItem", {"Dimensions": "3 2", "Format": "XML", "NumberType": "Int"}
    )
    sel.text = f"0 {column} 1 1 {n} 1"  # start, stride, count per axis
    _hdf_item(slab, h5_name, f"{info.group}/{name}", (n, k), ds.dtype)


def xdmf_tree(
    infos: list[SnapshotInfo], h5_name: str, mesh_h5: str | None = None
) -> ET.ElementTree:
    root = ET.Element("Xdmf", {"Version": "3.0", "xmlns:xi": "http://www.w3.org/2001/XInclude"})
    domain = ET.SubElement(root, "Domain")
    coll = ET.SubElement(
        domain,
        "Grid",
        {"Name": "particles", "GridType": "Collection", "CollectionType": "Temporal"},
    )
    for info in infos:
        _grid(coll, info, h5_name, mesh_h5)
    tree = ET.ElementTree(root)
    ET.indent(tree, space=" ")
    return tree


def write_xdmf(
    xdmf_path: str | Path,
    h5_path: str | Path,
    infos: list[SnapshotInfo],
    mesh_h5_path: str | Path | None = None,
) -> Path:
    """(Re)write the XDMF file for these snapshots, atomically (temp file, then rename), so a
    viewer never reads a half-written file. ``h5_path`` (and ``mesh_h5_path``, where the
    element systems' snapshots are) are referenced relative to the XDMF."""
    xdmf_path = Path(xdmf_path)
    here = xdmf_path.resolve().parent
    h5_name = os.path.relpath(Path(h5_path).resolve(), here)
    mesh_name = (
        None
        if mesh_h5_path is None
        else Path(os.path.relpath(Path(mesh_h5_path).resolve(), here)).as_posix()
    )
    tree = xdmf_tree(infos, Path(h5_name).as_posix(), mesh_name)
    tmp = xdmf_path.with_suffix(xdmf_path.suffix + ".tmp")
    with open(tmp, "wb") as fh:
        fh.write(b'<?xml version="1.0" ?>\n<!DOCTYPE Xdmf SYSTEM "Xdmf.dtd" []>\n')
        tree.write(fh, encoding="utf-8", xml_declaration=False)
        fh.write(b"\n")
    os.replace(tmp, xdmf_path)
    return xdmf_path
