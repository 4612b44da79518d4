#!/usr/bin/python3
"""Reads .vtp files with VTK's own reader (Debian's python3-vtk9, what ParaView is built on) and
prints, as one JSON object per file, what a viewer would see: counts of points, polys, lines and
line segments, whether the reader reported an error, and every cell, point and field array with
its type, tuple count, components, range and (scalars) sum; strings: the values. Exit 3 when VTK is not installed, so
a test can skip.

  /usr/bin/python3 tests/support/read_vtp.py a.vtp [b.vtp ...]
"""
import json
import sys

try:
    import vtk
except ImportError:
    print("python3-vtk9 is not installed", file=sys.stderr)
    sys.exit(3)


class ErrorObserver:
    def __init__(self):
        self.messages = []

    def __call__(self, obj, event):
        self.messages.append(event)


def arrays(data):
    out = {}
    for i in range(data.GetNumberOfArrays()):
        a = data.GetAbstractArray(i)
        entry = {"type": a.GetDataTypeAsString(), "tuples": a.GetNumberOfTuples(), "components": a.GetNumberOfComponents()}
        if isinstance(a, vtk.vtkStringArray):
            entry["values"] = [a.GetValue(k) for k in range(a.GetNumberOfValues())]
        elif a.GetNumberOfTuples() > 0:
            lo, hi = a.GetRange(-1 if a.GetNumberOfComponents() > 1 else 0)
            entry["range"] = [lo, hi]
            if a.GetNumberOfComponents() == 1:
                entry["sum"] = sum(a.GetTuple1(k) for k in range(a.GetNumberOfTuples()))
        out[a.GetName()] = entry
    return out


def read(path):
    reader = vtk.vtkXMLPolyDataReader()
    errors = ErrorObserver()
    reader.AddObserver("ErrorEvent", errors)
    reader.GetExecutive().AddObserver("ErrorEvent", errors)
    reader.SetFileName(path)
    reader.Update()
    pd = reader.GetOutput()
    bounds = pd.GetBounds() if pd.GetNumberOfPoints() > 0 else None
    segments = 0
    lines = pd.GetLines()
    ids = vtk.vtkIdList()
    lines.InitTraversal()
    while lines.GetNextCell(ids):
        segments += ids.GetNumberOfIds() - 1
    return {
        "file": path,
        "errors": len(errors.messages) + (1 if reader.GetErrorCode() else 0),
        "points": pd.GetNumberOfPoints(),
        "polys": pd.GetNumberOfPolys(),
        "lines": pd.GetNumberOfLines(),
        "line_segments": segments,
        "bounds": list(bounds) if bounds else None,
        "cell_data": arrays(pd.GetCellData()),
        "point_data": arrays(pd.GetPointData()),
        "field_data": arrays(pd.GetFieldData()),
    }


if __name__ == "__main__":
    for p in sys.argv[1:]:
        print(json.dumps(read(p)))
