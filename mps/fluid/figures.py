"""PNG snapshots of MPS runs: matplotlib scatter (2-D) or pyvista off-screen points (3-D).

2-D figures use :class:`matplotlib.figure.Figure` (Agg, no pyplot state); 3-D ones a pyvista
off-screen plotter.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dem_terrains.atomic import atomic_path


def snapshot(path: Path, x_fluid: np.ndarray, speed: np.ndarray, pressure: np.ndarray,
             x_wall: np.ndarray, time_s: float, title: str = "") -> Path:
    """Write a snapshot coloured by speed and pressure; return its path."""
    if x_fluid.shape[1] == 3:
        return _snapshot_3d(path, x_fluid, speed, x_wall, time_s, title)
    # lazy for start-up speed: matplotlib loads only when this runs
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4.2), dpi=110)
    axes = fig.subplots(1, 2)
    for ax, values, label, cmap in ((axes[0], speed, "speed (m/s)", "viridis"),
                                    (axes[1], pressure, "pressure (Pa)", "magma")):
        size = max(1.0, min(30.0, 4.0e4 / max(len(x_fluid), 1)))
        if len(x_wall):
            ax.scatter(x_wall[:, 0], x_wall[:, 1], s=size, c="0.75", marker="s", linewidths=0)
        sc = ax.scatter(x_fluid[:, 0], x_fluid[:, 1], s=size, c=values, cmap=cmap, linewidths=0)
        fig.colorbar(sc, ax=ax, label=label, shrink=0.85)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    fig.suptitle(f"{title}  t = {time_s:.4g} s".strip())
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp)
    return path


def _snapshot_3d(path: Path, x_fluid, speed, x_wall, time_s, title):
    # lazy for start-up speed: pyvista loads only when this runs
    import pyvista as pv

    pv.OFF_SCREEN = True
    plotter = pv.Plotter(off_screen=True, window_size=(1000, 700))
    if len(x_wall):
        plotter.add_points(np.asarray(x_wall, dtype=float), color="lightgray", point_size=2, opacity=0.3)
    plotter.add_points(np.asarray(x_fluid, dtype=float), scalars=np.asarray(speed, dtype=float),
                       point_size=4, scalar_bar_args={"title": "speed (m/s)"})
    plotter.add_text(f"{title}  t = {time_s:.4g} s", font_size=10)
    plotter.view_isometric()
    with atomic_path(path) as tmp:
        plotter.screenshot(str(tmp))
    plotter.close()
    return path


def profile_figure(path: Path, y: np.ndarray, u: np.ndarray, y_ref: np.ndarray, u_ref: np.ndarray,
                   title: str, xlabel: str = "u (m/s)") -> Path:
    """Velocity profile of the particles against a reference curve."""
    # lazy for start-up speed: matplotlib loads only when this runs
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5, 4.5), dpi=110)
    ax = fig.subplots()
    ax.plot(u_ref, y_ref, "k-", label="reference")
    ax.plot(u, y, "o", ms=3, label="MPS particles")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("y (m)")
    ax.set_title(title)
    ax.legend()
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp)
    return path


def front_figure(path: Path, T: np.ndarray, Z: np.ndarray, references: dict, title: str) -> Path:
    """Dam-break front Z = x/a against T = t sqrt(2g/a) with reference data sets."""
    # lazy for start-up speed: matplotlib loads only when this runs
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.5, 4.2), dpi=110)
    ax = fig.subplots()
    ax.plot(T, Z, "-", label="this run")
    for (label, data), marker in zip(references.items(), ("o", "s", "^")):
        ax.plot(data[:, 0], data[:, 1], marker, ms=4, label=label)
    ax.set_xlabel("T = t sqrt(2g/a)")
    ax.set_ylabel("Z = front / a")
    ax.set_title(title)
    ax.legend()
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp)
    return path
