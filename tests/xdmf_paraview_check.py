"""The XDMF sidecar read by ParaView's own readers: the legacy "XDMF Reader" (XDMFReader) and the
two Xdmf3 readers (Xdmf3ReaderS, Xdmf3ReaderT), as a user opening RUN.xdmf in ParaView would.

usage: pvbatch xdmf_paraview_check.py RUN.h5 RUN.xdmf

Run by tests/xdmf_paraview_check.sh (which makes the run file). For each reader: every snapshot
time is offered, and at the first and the last the points equal the run file's /snapshots/x, the
cells are the mesh's (triangles, quads, cables), and the node field u and the cell fields
tension and membrane_state equal the run file's datasets (read with h5py). Exit 77 (skipped)
without h5py in ParaView's Python.
"""
import sys

try:
    import h5py
    import numpy as np
    from paraview import servermanager as sm
    from paraview import simple
    from vtk.numpy_interface import dataset_adapter as dsa
except ImportError as e:  # pragma: no cover
    print(f"skipped: {e}")
    sys.exit(77)

h5_path, xdmf_path = sys.argv[1:3]
f = h5py.File(h5_path, "r")
times = f["/snapshots/t"][:]
tri, quad, cable = f["/mesh/tri"][:], f["/mesh/quad"][:], f["/mesh/cable"][:]
n_cells = len(tri) + len(quad) + len(cable)
assert len(times) >= 3, times

VTK_LINE, VTK_POLY_LINE, VTK_TRIANGLE, VTK_QUAD = 3, 4, 5, 9  # XDMF's two-node Polyline reads as either


def merged(source):
    """The reader's output as one unstructured grid (the Xdmf3 readers give a multiblock)."""
    m = simple.MergeBlocks(Input=source)
    m.UpdatePipeline()
    return dsa.WrapDataObject(sm.Fetch(m))


for name in ("XDMFReader", "Xdmf3ReaderS", "Xdmf3ReaderT"):
    # The legacy reader's property is FileNames, the Xdmf3 readers' FileName.
    reader = simple.XDMFReader(FileNames=[xdmf_path]) if name == "XDMFReader" else \
        getattr(simple, name)(FileName=[xdmf_path])
    offered = list(reader.TimestepValues)
    assert np.allclose(offered, times, rtol=0, atol=1e-12), (name, offered, times)
    for k in (0, len(times) - 1):
        reader.UpdatePipeline(times[k])
        g = merged(reader)
        assert g.GetNumberOfCells() == n_cells, (name, g.GetNumberOfCells(), n_cells)
        types = np.array([g.GetCellType(i) for i in range(g.GetNumberOfCells())])
        line = (types == VTK_LINE) | (types == VTK_POLY_LINE)
        assert (types == VTK_TRIANGLE).sum() == len(tri) and (types == VTK_QUAD).sum() == len(quad), name
        assert line.sum() == len(cable), name
        x = np.asarray(g.Points)
        assert np.allclose(x, f["/snapshots/x"][k], rtol=0, atol=1e-12), (name, k)
        assert np.array_equal(np.asarray(g.PointData["u"]), f["/snapshots/u"][k]), (name, k)
        # Cell fields, in the reader's cell order: cables by their line type, membranes by the others.
        tension = np.asarray(g.CellData["tension"])
        assert np.array_equal(tension[line], f["/snapshots/cable_tension"][k]), (name, k)
        state = np.asarray(g.CellData["membrane_state"])
        membrane = state[~line]
        assert np.array_equal(np.sort(membrane), np.sort(f["/snapshots/membrane_state"][k])), (name, k)
    print(f"{name}: {len(offered)} times, {n_cells} cells; points, u, tension and membrane_state agree")
    simple.Delete(reader)
print(f"ParaView read {xdmf_path} with all three XDMF readers")
