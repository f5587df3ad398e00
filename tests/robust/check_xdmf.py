#!/usr/bin/python3
"""Checks that results.xdmf opens in ParaView's sense: well-formed XDMF 3 whose every HDF DataItem
points to a dataset that exists in the HDF5 file with the declared shape and number type, whose
topology sizes agree with the data, and whose node/cell attributes have one value per node/cell.
usage: check_xdmf.py results.xdmf"""
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np


def fail(msg):
    print("check_xdmf: FAIL:", msg)
    sys.exit(1)


def main(path):
    root = ET.parse(path).getroot()
    if root.tag != "Xdmf":
        fail("root element is %s, not Xdmf" % root.tag)
    base = os.path.dirname(os.path.abspath(path))
    files = {}
    checked = 0

    def dataset(item):
        nonlocal checked
        if item.get("Format") != "HDF":
            fail("DataItem with format %s" % item.get("Format"))
        ref = item.text.strip()
        if ":" not in ref:
            fail("DataItem '%s' is not FILE:/path" % ref)
        name, inner = ref.split(":", 1)
        full = os.path.join(base, name)
        if full not in files:
            if not os.path.exists(full):
                fail("%s points to missing file %s" % (ref, full))
            files[full] = h5py.File(full, "r")
        h = files[full]
        if inner not in h or not isinstance(h[inner], h5py.Dataset):
            fail("%s: no dataset %s" % (name, inner))
        d = h[inner]
        dims = tuple(int(x) for x in item.get("Dimensions").split())
        if d.shape != dims:
            fail("%s has shape %s, the XDMF says %s" % (inner, d.shape, dims))
        kind = item.get("NumberType", "Float")
        want = {"Float": "f", "Int": "i", "UInt": "u", "UChar": "u", "Char": "i"}[kind]
        if d.dtype.kind != want:
            fail("%s has type %s, the XDMF says %s" % (inner, d.dtype, kind))
        if int(item.get("Precision", d.dtype.itemsize)) != d.dtype.itemsize:
            fail("%s has %d bytes per value, the XDMF says %s" % (inner, d.dtype.itemsize, item.get("Precision")))
        checked += 1
        return d

    grids = root.findall("./Domain/Grid/Grid")
    if not grids:
        fail("no grids in the temporal collection")
    for g in grids:
        topo = g.find("Topology")
        conn = dataset(topo.find("DataItem"))
        ncell = int(topo.get("NumberOfElements"))
        if conn.shape[0] != ncell or topo.get("TopologyType") != "Triangle" or conn.shape[1] != 3:
            fail("grid %s: topology sizes disagree" % g.get("Name"))
        geo = g.find("Geometry")
        coords = [dataset(i) for i in geo.findall("DataItem")]
        if geo.get("GeometryType") != "X_Y" or len(coords) != 2:
            fail("grid %s: geometry is not X_Y" % g.get("Name"))
        nnode = coords[0].shape[0]
        c = conn[...]
        if c.min() < 0 or c.max() >= nnode:
            fail("grid %s: connectivity refers to nodes outside 0..%d" % (g.get("Name"), nnode - 1))
        for a in g.findall("Attribute"):
            d = dataset(a.find("DataItem"))
            n = nnode if a.get("Center") == "Node" else ncell
            if d.shape[0] != n:
                fail("attribute %s of grid %s: %d values for %d %ss" % (a.get("Name"), g.get("Name"), d.shape[0], n,
                                                                      a.get("Center").lower()))
            if not np.all(np.isfinite(d[...])):
                fail("attribute %s of grid %s has non-finite values" % (a.get("Name"), g.get("Name")))
        if g.find("Time") is None:
            fail("grid %s has no time" % g.get("Name"))
    print("check_xdmf: %d grids, %d datasets, all present with the declared shape and type" % (len(grids), checked))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    main(sys.argv[1])
