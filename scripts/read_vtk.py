#!/usr/bin/python3
"""Reads crushbench's ParaView output back with VTK's own readers and prints what it found as JSON.

Usage: read_vtk.py FILE.vtp|FILE.pvd ...
For a .vtp: {"points", "polys", "lines", "cell_arrays": {name: {"tuples", "min", "max"}}, "errors"}.
For a .pvd: {"datasets": n, "files_missing": [...], "timesteps": [...]} (each referenced .vtp is read too).
Used by tests/app/vtk_readback_test.cpp; it exits 1 if VTK reported an error while reading.
"""
import json
import os
import sys
import xml.etree.ElementTree as ET

from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader


class ErrorObserver:
    def __init__(self):
        self.messages = []

    def __call__(self, obj, event, *args):
        self.messages.append(event)


def read_vtp(path):
    reader = vtkXMLPolyDataReader()
    observer = ErrorObserver()
    reader.AddObserver(vtkCommand.ErrorEvent, observer)
    reader.SetFileName(path)
    reader.Update()
    data = reader.GetOutput()
    arrays = {}
    cd = data.GetCellData()
    for i in range(cd.GetNumberOfArrays()):
        a = cd.GetArray(i)
        lo, hi = a.GetRange() if a.GetNumberOfTuples() > 0 else (0.0, 0.0)
        arrays[a.GetName()] = {"tuples": a.GetNumberOfTuples(), "min": lo, "max": hi}
    return {
        "points": data.GetNumberOfPoints(),
        "polys": data.GetNumberOfPolys(),
        "lines": data.GetNumberOfLines(),
        "cell_arrays": arrays,
        "errors": len(observer.messages) + (0 if reader.GetErrorCode() == 0 else 1),
    }


def read_pvd(path):
    root = ET.parse(path).getroot()
    base = os.path.dirname(path)
    out = {"datasets": 0, "files_missing": [], "timesteps": [], "errors": 0}
    for ds in root.iter("DataSet"):
        out["datasets"] += 1
        out["timesteps"].append(float(ds.get("timestep")))
        f = os.path.join(base, ds.get("file"))
        if not os.path.isfile(f):
            out["files_missing"].append(ds.get("file"))
        else:
            out["errors"] += read_vtp(f)["errors"]
    return out


def main(argv):
    result = {}
    errors = 0
    for path in argv[1:]:
        r = read_pvd(path) if path.endswith(".pvd") else read_vtp(path)
        errors += r["errors"]
        result[path] = r
    print(json.dumps(result))
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
