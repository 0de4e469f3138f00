"""PNG renders of granular runs, coloured by layer (material).

- particles: 2-D with matplotlib (circles, walls as lines), 3-D with pyvista off screen (sphere glyphs,
  walls as translucent rectangles);
- surface: the paper's "surfaced" model, a reconstructed surface of the particle cloud — the iso-line
  (2-D) or iso-surface (3-D) of a Gaussian-splatted particle density at half the bulk value, coloured
  by the layer of the nearest particle;
- energies: the energy budget of ``timeseries.csv`` over time.

Slope cases are drawn in the world frame (the box tilted), using :attr:`Setup.to_world`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dem_terrains.atomic import atomic_path

#: the paper's colours: settled snow yellow, new snow red; further materials after them
LAYER_COLORS = ("#e8c21a", "#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#8c564b")
WALL_COLOR = "#555555"


def _color(index: int) -> str:
    return LAYER_COLORS[index % len(LAYER_COLORS)]


def world_points(x: np.ndarray, to_world) -> np.ndarray:
    rotation, offset = to_world
    return x @ np.asarray(rotation).T + offset


def density_grid(points: np.ndarray, radius: float, spacing: float, dims: int):
    """Gaussian-splatted particle density on a grid (value ~1 inside the bulk).

    Each particle adds a Gaussian of standard deviation ``radius`` normalised so that a packing of
    solid fraction ~0.6 (3-D) / 0.8 (2-D) gives about 1.
    """
    # lazy for start-up speed: scipy loads only when this runs
    from scipy.ndimage import gaussian_filter

    lo = points[:, :dims].min(axis=0) - 4 * radius
    hi = points[:, :dims].max(axis=0) + 4 * radius
    shape = np.maximum(2, np.ceil((hi - lo) / spacing).astype(int) + 1)
    counts, _ = np.histogramdd(points[:, :dims], bins=shape, range=list(zip(lo, lo + spacing * shape)))
    cell = spacing ** dims
    grain = (4.0 / 3.0 * np.pi * radius ** 3) if dims == 3 else np.pi * radius ** 2
    bulk = 0.6 if dims == 3 else 0.8
    field = gaussian_filter(counts * grain / (cell * bulk), sigma=radius / spacing, mode="constant")
    return field, lo, spacing


def _figure(size=(8, 5)):
    # lazy for start-up speed: matplotlib loads only when this runs
    from matplotlib.figure import Figure

    return Figure(figsize=size, dpi=120)


def _save(fig, path: Path) -> Path:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    return path


def _wall_lines_2d(ax, walls, to_world):
    for w in walls:
        if not np.isfinite(w.half_u):
            continue
        ends = np.array([w.center - w.u * w.half_u, w.center + w.u * w.half_u])
        pts = world_points(ends, to_world)
        ax.plot(pts[:, 0], pts[:, 2], color=WALL_COLOR, lw=1.5)


def particles_2d(path: Path, x, radius, material, names, walls, to_world, title: str, ax=None) -> Path | None:
    """Disks coloured by layer in the world x-z plane."""
    # lazy for start-up speed: matplotlib loads only when this runs
    from matplotlib.collections import EllipseCollection

    fig = None
    if ax is None:
        fig = _figure()
        ax = fig.add_subplot(1, 1, 1)
    pts = world_points(x, to_world)
    colors = [_color(int(m)) for m in material]
    coll = EllipseCollection(2 * radius, 2 * radius, np.zeros(len(radius)), units="xy",
                             offsets=pts[:, [0, 2]], offset_transform=ax.transData, facecolors=colors,
                             edgecolors="none")
    ax.add_collection(coll)
    _wall_lines_2d(ax, walls, to_world)
    _limits(ax, pts[:, [0, 2]], walls, to_world)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(title)
    _legend(ax, names, material)
    if fig is not None:
        return _save(fig, path)
    return None


def _limits(ax, pts2, walls, to_world):
    extra = [pts2]
    for w in walls:
        if np.isfinite(w.half_u):
            ends = world_points(np.array([w.center - w.u * w.half_u, w.center + w.u * w.half_u]), to_world)
            extra.append(ends[:, [0, 2]])
    allp = np.concatenate(extra)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.03 * (hi - lo).max()
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)


def _legend(ax, names, material):
    # lazy for start-up speed: matplotlib loads only when this runs
    from matplotlib.patches import Patch

    present = sorted(set(int(m) for m in material))
    ax.legend(handles=[Patch(color=_color(k), label=names[k]) for k in present], loc="upper right", fontsize=8)


def surface_2d(path: Path, x, radius, material, names, walls, to_world, title: str) -> Path:
    """Filled iso-line (level 0.5) of the splatted density, coloured by the nearest particle's layer."""
    # lazy for start-up speed: scipy loads only when this runs
    from scipy.spatial import cKDTree

    pts = world_points(x, to_world)[:, [0, 2]]
    r = float(np.median(radius))
    field, lo, h = density_grid(pts, r, 0.25 * r, 2)
    gx = lo[0] + h * (np.arange(field.shape[0]) + 0.5)
    gz = lo[1] + h * (np.arange(field.shape[1]) + 0.5)
    X, Z = np.meshgrid(gx, gz, indexing="ij")
    _, nearest = cKDTree(pts).query(np.column_stack([X.ravel(), Z.ravel()]))
    layer = np.asarray(material)[nearest].reshape(X.shape).astype(float)
    fig = _figure()
    ax = fig.add_subplot(1, 1, 1)
    # lazy for start-up speed: matplotlib loads only when this runs
    from matplotlib.colors import ListedColormap

    count = max(int(np.max(material)) + 1, 1)
    cmap = ListedColormap([_color(k) for k in range(count)])
    masked = np.ma.masked_where(field < 0.5, layer)
    ax.pcolormesh(X, Z, masked, cmap=cmap, vmin=-0.5, vmax=count - 0.5, shading="nearest")
    ax.contour(X, Z, field, levels=[0.5], colors="k", linewidths=0.8)
    _wall_lines_2d(ax, walls, to_world)
    _limits(ax, pts, walls, to_world)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(title)
    _legend(ax, names, material)
    return _save(fig, path)


def _plotter():
    # lazy for start-up speed: pyvista loads only when this runs
    import pyvista as pv

    pv.OFF_SCREEN = True
    try:
        # lazy for start-up speed: vtk loads only when this runs
        import vtk

        vtk.vtkLogger.SetStderrVerbosity(vtk.vtkLogger.VERBOSITY_OFF)
    except Exception:  # pragma: no cover - logging control only
        pass
    plotter = pv.Plotter(off_screen=True, window_size=(1200, 800))
    plotter.set_background("white")
    return pv, plotter


def _walls_3d(pv, plotter, walls, to_world):
    rotation, offset = to_world
    for w in walls:
        if not (np.isfinite(w.half_u) and np.isfinite(w.half_w)) or w.name.startswith("mould"):
            continue
        corners = world_points(w.corners(), to_world)
        face = pv.PolyData(corners, faces=np.array([4, 0, 1, 2, 3]))
        plotter.add_mesh(face, color=WALL_COLOR, opacity=0.15, show_edges=True, edge_color=WALL_COLOR)


def _camera(plotter, pts):
    center = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    span = float((pts.max(axis=0) - pts.min(axis=0)).max())
    plotter.camera.focal_point = center
    plotter.camera.position = center + span * np.array([0.9, -1.6, 1.0])
    plotter.camera.up = (0.0, 0.0, 1.0)


def particles_3d(path: Path, x, radius, material, names, walls, to_world, title: str) -> Path:
    """Spheres coloured by layer, walls translucent, off-screen pyvista."""
    pv, plotter = _plotter()
    pts = world_points(x, to_world)
    for k in sorted(set(int(m) for m in material)):
        sel = np.asarray(material) == k
        cloud = pv.PolyData(pts[sel])
        cloud.point_data["diameter"] = 2 * radius[sel]
        glyphs = cloud.glyph(geom=pv.Sphere(radius=0.5, theta_resolution=10, phi_resolution=10),
                             scale="diameter", orient=False)
        plotter.add_mesh(glyphs, color=_color(k), label=names[k], smooth_shading=True)
    _walls_3d(pv, plotter, walls, to_world)
    shown = [w for w in walls if np.isfinite(w.half_u) and np.isfinite(w.half_w) and not w.name.startswith("mould")]
    allp = np.concatenate([pts] + [world_points(w.corners(), to_world) for w in shown])
    _camera(plotter, allp)
    plotter.add_legend(bcolor="white", size=(0.15, 0.1))
    plotter.add_text(title, font_size=10, color="black")
    return _screenshot(plotter, path)


def surface_3d(path: Path, x, radius, material, names, walls, to_world, title: str) -> Path:
    """Iso-surface (level 0.5) of the splatted density, coloured by the nearest particle's layer."""
    # lazy for start-up speed: scipy loads only when this runs
    from scipy.spatial import cKDTree

    pv, plotter = _plotter()
    pts = world_points(x, to_world)
    r = float(np.median(radius))
    field, lo, h = density_grid(pts, r, 0.5 * r, 3)
    grid = pv.ImageData(dimensions=field.shape, spacing=(h, h, h), origin=tuple(lo + 0.5 * h))
    grid.point_data["density"] = field.ravel(order="F")
    surface = grid.contour([0.5], scalars="density")
    if surface.n_points:
        _, nearest = cKDTree(pts).query(surface.points)
        layer = np.asarray(material)[nearest]
        colors = np.array([[int(_color(int(k))[i:i + 2], 16) for i in (1, 3, 5)] for k in layer], dtype=np.uint8)
        surface.point_data["rgb"] = colors
        plotter.add_mesh(surface, scalars="rgb", rgb=True, smooth_shading=True)
    _walls_3d(pv, plotter, walls, to_world)
    _camera(plotter, pts)
    plotter.add_text(title, font_size=10, color="black")
    return _screenshot(plotter, path)


def _screenshot(plotter, path: Path) -> Path:
    with atomic_path(path) as tmp:
        plotter.screenshot(str(tmp))
    plotter.close()
    return path


def energies(path: Path, columns, rows, title: str) -> Path:
    """The energy budget over time from the time-series rows."""
    data = np.asarray(rows, dtype=float)
    t = data[:, columns.index("time_s")]
    fig = _figure()
    ax = fig.add_subplot(1, 1, 1)
    base = data[0, columns.index("energy_total_J")]
    for name in columns:
        if name.endswith("_J") and name != "energy_change_J":
            ax.plot(t, data[:, columns.index(name)] - (base if name == "energy_total_J" else 0.0),
                    label=name.replace("_J", "") + (" - E(0)" if name == "energy_total_J" else ""))
    ax.set_xlabel("time (s)")
    ax.set_ylabel("energy (J)")
    ax.set_title(title)
    ax.legend(fontsize=7)
    return _save(fig, path)


def comparison_2d(path: Path, panels, names, walls, to_world, title: str) -> Path:
    """Side-by-side particle pictures (``panels``: list of (label, x, radius, material))."""
    fig = _figure((12, 4.5))
    for k, (label, x, radius, material) in enumerate(panels):
        ax = fig.add_subplot(1, len(panels), k + 1)
        particles_2d(path, x, radius, material, names, walls, to_world, label, ax=ax)
    fig.suptitle(title)
    return _save(fig, path)
