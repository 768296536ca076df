"""The XDMF sidecar read by a real reader (meshio), not by the writer's own parser.

usage: xdmf_meshio_check.py PARABENCH SCENE.json WORKDIR

Runs a short simulation of SCENE with a snapshot at every output, reads RUN.xdmf with
meshio.xdmf.TimeSeriesReader and checks geometry, topology, node and cell attributes of every
step against the run file's own datasets (read with h5py). Exit 77 (skipped) without meshio.
"""
import os
import shutil
import subprocess
import sys

try:
    import h5py
    import meshio
    import numpy as np
except ImportError as e:  # pragma: no cover
    print(f"skipped: {e} (apt-get install python3-meshio python3-h5py)")
    sys.exit(77)

exe, scene, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)  # a fresh run file each time (parabench never replaces one unasked)
os.makedirs(work, exist_ok=True)
h5_path = os.path.join(work, "run.h5")
subprocess.run([exe, "--scene", scene, "--t-end", "0.05", "--output-every", "0.01", "--snapshot-every", "1",
                "--out", h5_path, "--quiet"], check=True, stdout=subprocess.DEVNULL)

f = h5py.File(h5_path, "r")
times = f["/snapshots/t"][:]
x0 = f["/mesh/x0"][:]
tri, quad, cable = f["/mesh/tri"][:], f["/mesh/quad"][:], f["/mesh/cable"][:]
assert len(times) >= 5, times
n_membranes = len(tri) + len(quad)
# Scene order of the membranes that are triangles, then quadrilaterals (the cell order).
kinds = f["/mesh/cell_kind"][:]
assert list(kinds[:n_membranes]).count(3) == len(tri)

with meshio.xdmf.TimeSeriesReader(os.path.join(work, "run.xdmf")) as r:
    points, cells = r.read_points_cells()
    blocks = {c.type: c.data for c in cells}
    assert np.array_equal(blocks["triangle"], tri), blocks["triangle"]
    assert np.array_equal(blocks["quad"], quad)
    assert np.array_equal(blocks["line"], cable)
    assert np.allclose(points, f["/snapshots/x"][0], rtol=0, atol=1e-14)
    assert r.num_steps == len(times), (r.num_steps, len(times))
    order = [c.type for c in cells]
    for k in range(r.num_steps):
        t, point_data, cell_data = r.read_data(k)
        assert t == times[k], (t, times[k])
        assert np.array_equal(point_data["u"], f["/snapshots/u"][k])
        assert np.array_equal(point_data["v"], f["/snapshots/v"][k])
        assert np.allclose(x0 + point_data["u"], f["/snapshots/x"][k], rtol=0, atol=1e-14)
        by_type = {name: dict(zip(order, arrays)) for name, arrays in cell_data.items()}
        assert np.array_equal(by_type["tension"]["line"], f["/snapshots/cable_tension"][k])
        stress = f["/snapshots/membrane_stress"][k]
        state = f["/snapshots/membrane_state"][k]
        strain = f["/snapshots/membrane_strain"][k]
        direction = f["/snapshots/membrane_stress_direction"][k]
        membrane_cells = np.concatenate([by_type["stress_1"]["triangle"], by_type["stress_1"]["quad"]])
        # The scene's membranes here are triangles first, so cell order is scene order.
        assert np.array_equal(membrane_cells, stress[:, 0])
        assert np.array_equal(np.concatenate([by_type["stress_2"]["triangle"], by_type["stress_2"]["quad"]]),
                              stress[:, 1])
        assert np.array_equal(np.concatenate([by_type["strain_1"]["triangle"], by_type["strain_1"]["quad"]]),
                              strain[:, 0])
        assert np.array_equal(np.concatenate([by_type["membrane_state"]["triangle"],
                                              by_type["membrane_state"]["quad"]]), state)
        assert np.array_equal(np.concatenate([by_type["stress_direction_1"]["triangle"],
                                              by_type["stress_direction_1"]["quad"]]), direction[:, 0, :])
        assert np.all(np.isnan(by_type["tension"]["triangle"])) and np.all(by_type["membrane_state"]["line"] == -1)
        assert set(np.unique(state)) <= {0, 1, 2}
print(f"meshio read {len(times)} snapshots of {h5_path}: geometry, topology, u, v and the cell fields agree")
