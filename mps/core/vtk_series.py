"""VTK frames of particles plus a ParaView ``.pvd`` collection that indexes them by time.

Each frame is a ``.vtp`` poly-data file of points with point data (velocity, pressure, layer ...),
written with pyvista; the ``.pvd`` file is rewritten atomically after every frame so that ParaView can
open a run while it is still going and a crashed run leaves a valid series.
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from dem_terrains.atomic import atomic_path, write_text


class VtkSeries:
    """A time series of particle frames.

    Parameters
    ----------
    out_dir : path
        Run directory; frames go to ``out_dir/frames/``, the collection to ``out_dir/<name>.pvd``.
    name : str
        Base name of the frames and the collection.

    Examples
    --------
    >>> import tempfile
    >>> series = VtkSeries(tempfile.mkdtemp(), "fluid")
    >>> _ = series.write(0.0, np.zeros((3, 2)), velocity=np.ones((3, 2)))
    >>> len(series.entries)
    1
    """

    def __init__(self, out_dir: str | Path, name: str = "particles"):
        self.out_dir = Path(out_dir)
        self.name = name
        self.entries: list[tuple[float, str]] = []

    @property
    def pvd_path(self) -> Path:
        return self.out_dir / f"{self.name}.pvd"

    def write(self, time_s: float, positions: np.ndarray, **point_data: np.ndarray) -> Path:
        """Write one frame. 2-D positions get z = 0; 2-component vectors get a zero third component."""
        # lazy for start-up speed: pyvista loads only when this runs
        import pyvista as pv

        points = as_3d(np.asarray(positions, dtype=float))
        cloud = pv.PolyData(points)
        for key, values in point_data.items():
            values = np.asarray(values)
            if values.ndim == 2 and values.shape[1] == 2:
                values = as_3d(values.astype(float))
            cloud.point_data[key] = values
        rel = f"frames/{self.name}_{len(self.entries):05d}.vtp"
        with atomic_path(self.out_dir / rel) as tmp:
            cloud.save(str(tmp), binary=True)
        self.entries.append((float(time_s), rel))
        self._write_pvd()
        return self.out_dir / rel

    def restore(self, entries: list) -> None:
        """Continue a series after a resume (``entries`` as saved from :attr:`entries`)."""
        self.entries = [(float(t), str(p)) for t, p in entries]
        self._write_pvd()

    def _write_pvd(self) -> None:
        lines = ['<?xml version="1.0"?>',
                 '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
                 "  <Collection>"]
        lines += [f'    <DataSet timestep="{t!r}" group="" part="0" file={quoteattr(p)}/>'
                  for t, p in self.entries]
        lines += ["  </Collection>", "</VTKFile>", ""]
        write_text(self.pvd_path, "\n".join(lines))


def as_3d(array: np.ndarray) -> np.ndarray:
    if array.ndim == 2 and array.shape[1] == 2:
        return np.column_stack([array, np.zeros(len(array))])
    return array


def read_pvd(path: str | Path) -> list[tuple[float, Path]]:
    """``(time, frame path)`` pairs of a ``.pvd`` collection."""
    # lazy for start-up speed: xml loads only when this runs
    import xml.etree.ElementTree as ET

    path = Path(path)
    root = ET.parse(path).getroot()
    return [(float(d.get("timestep")), path.parent / d.get("file")) for d in root.iter("DataSet")]
