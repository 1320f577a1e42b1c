"""Reads files that aerate wrote with independent readers: VTK's own legacy
reader (PyPI `vtk`) and `plyfile`. Prints one line per file:

    name count sum(x) sum(y) sum(z) sum(vx) sum(vy) sum(vz) sum(id) sum(radius) first(x) last(z)

with sums in float64, so the Rust side can compare them.
"""
import sys

import numpy as np


def vtk_arrays(path):
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy

    reader = vtk.vtkPolyDataReader()
    reader.SetFileName(path)
    # The defaults, as ParaView or a script would leave them: every array
    # aerate writes must be there without ReadAllScalarsOn().
    reader.Update()
    if reader.GetErrorCode() != 0:
        raise SystemExit(f"{path}: VTK reader error {reader.GetErrorCode()}")
    data = reader.GetOutput()
    p = vtk_to_numpy(data.GetPoints().GetData()).astype(np.float64)
    pd = data.GetPointData()
    v = vtk_to_numpy(pd.GetArray("velocity")).astype(np.float64)
    i = vtk_to_numpy(pd.GetArray("id")).astype(np.float64)
    r = vtk_to_numpy(pd.GetArray("radius")).astype(np.float64)
    if data.GetNumberOfVerts() != len(p):
        raise SystemExit(f"{path}: {data.GetNumberOfVerts()} vertices for {len(p)} points")
    return p, v, i, r


def ply_arrays(path):
    from plyfile import PlyData

    el = PlyData.read(path)["vertex"]
    col = lambda n: np.asarray(el[n], dtype=np.float64)
    p = np.stack([col("x"), col("y"), col("z")], axis=1)
    v = np.stack([col("vx"), col("vy"), col("vz")], axis=1)
    return p, v, col("id"), col("radius")


for path in sys.argv[1:]:
    p, v, i, r = vtk_arrays(path) if path.endswith(".vtk") else ply_arrays(path)
    s = [len(p), *p.sum(axis=0), *v.sum(axis=0), i.sum(), r.sum(), p[0, 0], p[-1, 2]]
    print(path.rsplit("/", 1)[-1], " ".join(repr(float(x)) if k else str(int(x)) for k, x in enumerate(s)))
