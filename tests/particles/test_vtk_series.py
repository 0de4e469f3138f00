"""VTK frames and the ParaView collection."""

import numpy as np
import pyvista as pv

from mps.core.vtk_series import VtkSeries, read_pvd


def test_series_writes_frames_and_pvd(tmp_path):
    series = VtkSeries(tmp_path, "fluid")
    pts = np.array([[0.0, 0.0], [1.0, 0.5]])
    for k in range(3):
        series.write(0.5 * k, pts + k, velocity=np.ones((2, 2)) * k, pressure=np.array([1.0, 2.0]))
    entries = read_pvd(series.pvd_path)
    assert [t for t, _ in entries] == [0.0, 0.5, 1.0]
    frame = pv.read(entries[2][1])
    assert frame.n_points == 2
    assert np.allclose(frame.points[:, :2], pts + 2) and np.allclose(frame.points[:, 2], 0)
    assert np.allclose(frame.point_data["velocity"], [[2, 2, 0], [2, 2, 0]])
    resumed = VtkSeries(tmp_path, "fluid")
    resumed.restore(series.entries[:2])
    assert len(read_pvd(resumed.pvd_path)) == 2
