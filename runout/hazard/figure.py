"""The hazard map: hillshade, reach probability, the threshold outlines, thalweg and runout points.

Object-oriented matplotlib (``Figure`` + Agg canvas, no pyplot state). Map coordinates of the terrain
(the DEM's CRS); the view is cropped to the reached area, the reference footprint and the thalweg.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import LightSource
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from runout.io.atomic import atomic_path
from runout.pointmass import layout as L


def _image(terrain, values) -> np.ndarray:
    arr = np.asarray(values, dtype=float).copy()
    arr[terrain.nodata_mask] = np.nan
    return arr.reshape(terrain.shape)


def _hillshade(z: np.ndarray, dx: float) -> np.ndarray:
    valid = np.isfinite(z)
    filled = np.where(valid, z, np.nanmin(z))
    shade = np.flipud(LightSource(azdeg=315.0, altdeg=45.0).hillshade(np.flipud(filled), dx=dx, dy=dx))
    return np.where(valid, shade, np.nan)


def _view(terrain, masks, thalweg, margin_m: float) -> tuple[float, float, float, float]:
    x, y = terrain.node_xy()
    sel = np.zeros(x.size, dtype=bool)
    for m in masks:
        sel |= m
    xs, ys = list(x[sel]), list(y[sel])
    if thalweg is not None:
        xs += list(thalweg.xy[:, 0])
        ys += list(thalweg.xy[:, 1])
    if not xs:
        return float(x.min()), float(x.max()), float(y.min()), float(y.max())
    return (max(min(xs) - margin_m, x.min()), min(max(xs) + margin_m, x.max()),
            max(min(ys) - margin_m, y.min()), min(max(ys) + margin_m, y.max()))


def plot_hazard_map(setup, fields: dict, theirs, comparison: dict, nominal_run, path: Path, *,
                    dpi: int = 150) -> Path:
    """Write ``hazard_map.png`` and return its path."""
    terrain = setup.terrain
    nrows, ncols = terrain.shape
    dx = terrain.cell_size_m
    x0, y0 = (float(v) for v in terrain.grid.xy_of_lower_left)
    extent = (x0 - 0.5 * dx, x0 + (ncols - 0.5) * dx, y0 - 0.5 * dx, y0 + (nrows - 0.5) * dx)
    xc = x0 + dx * np.arange(ncols)
    yc = y0 + dx * np.arange(nrows)
    thr = setup.threshold_kpa
    reach = fields["reach_probability"]
    ours = np.nan_to_num(fields[fields["comparison_key"]], nan=-np.inf) > thr
    ref = None if theirs is None else np.nan_to_num(theirs, nan=-np.inf) > thr
    masks = [reach > 0] + ([ref] if ref is not None else [])
    view = _view(terrain, masks, setup.thalweg, margin_m=max(150.0, 20 * dx))
    aspect = (view[3] - view[2]) / max(view[1] - view[0], 1e-9)
    width = 8.0
    fig = Figure(figsize=(width, float(np.clip(width * aspect * 0.85 + 1.2, 4.0, 12.0))), dpi=dpi,
                 layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    z = _image(terrain, terrain.elevation)
    ax.imshow(np.ma.masked_invalid(_hillshade(z, dx)), origin="lower", extent=extent, cmap="gray",
              vmin=0.0, vmax=1.0, interpolation="bilinear")
    zmin, zmax = np.nanmin(z), np.nanmax(z)
    step = max(10.0, float(np.round((zmax - zmin) / 20.0, -1)))
    ax.contour(xc, yc, np.ma.masked_invalid(z), levels=np.arange(np.ceil(zmin / step) * step, zmax, step),
               colors="k", linewidths=0.3, alpha=0.35)
    shown = np.ma.masked_where(~(_image(terrain, reach) > 0), _image(terrain, reach))
    im = ax.imshow(shown, origin="lower", extent=extent, cmap="YlOrRd", vmin=0.0, vmax=1.0, alpha=0.75,
                   interpolation="nearest")
    fig.colorbar(im, ax=ax, label="reach probability (-)", shrink=0.8, pad=0.02)
    handles = []
    if ours.any():
        ax.contour(xc, yc, _image(terrain, ours.astype(float)), levels=[0.5], colors="#5a0000", linewidths=1.4)
        handles.append(Line2D([], [], color="#5a0000", linewidth=1.4,
                              label=f"ours: {fields['comparison_key'].replace('max_pressure_', '')} "
                                    f"pressure > {thr:g} kPa"))
    if ref is not None and ref.any():
        ax.contour(xc, yc, _image(terrain, ref.astype(float)), levels=[0.5], colors="#0050d0", linewidths=1.4,
                   linestyles="--")
        handles.append(Line2D([], [], color="#0050d0", linewidth=1.4, linestyle="--",
                              label=f"reference: peak pressure > {thr:g} kPa"))
    if setup.release_nodes.size:
        rel = np.zeros(terrain.grid.number_of_nodes)
        rel[setup.release_nodes] = 1.0
        ax.contour(xc, yc, rel.reshape(terrain.shape), levels=[0.5], colors="#8000a0", linewidths=1.2, zorder=6)
        handles.append(Line2D([], [], color="#8000a0", linewidth=1.0, label="release"))
    main = nominal_run.point_records(0)
    ax.plot(main[:, L.R_X], main[:, L.R_Y], color="k", linewidth=0.8, zorder=5)
    handles.append(Line2D([], [], color="k", linewidth=0.8, label="nominal main path"))
    if setup.thalweg is not None:
        ax.plot(setup.thalweg.xy[:, 0], setup.thalweg.xy[:, 1], color="#00c8c8", linewidth=1.2, zorder=4)
        handles.append(Line2D([], [], color="#00c8c8", linewidth=1.2, label="thalweg"))
    o = comparison.get("ours")
    if o is not None:
        ax.plot(o["x_runout_m"], o["y_runout_m"], marker="X", color="#c00000", markersize=10, zorder=7,
                markeredgecolor="w")
        handles.append(Line2D([], [], marker="X", color="#c00000", linestyle="none", markersize=9,
                              label=f"our runout point ({o['runout_angle_deg']:.2f} deg)"))
    r = comparison.get("reference")
    if r is not None and "sRunout" in r and setup.thalweg is not None:
        p = setup.thalweg.point_at([r["sRunout"]])[0]
        ax.plot(p[0], p[1], marker="X", color="#0050d0", markersize=10, zorder=7, markeredgecolor="w")
        handles.append(Line2D([], [], marker="X", color="#0050d0", linestyle="none", markersize=9,
                              label=f"reference runout point ({r.get('runoutAngle', float('nan')):.2f} deg)"))
    ab = ((comparison.get("calibration") or {}).get("source") or {}).get("alphabeta")
    if ab is not None and setup.thalweg is not None and np.isfinite(ab["s_runout_m"]):
        p = setup.thalweg.point_at([ab["s_runout_m"]])[0]
        ax.plot(p[0], p[1], marker="D", color="#e0a000", markersize=8, zorder=7, markeredgecolor="k")
        handles.append(Line2D([], [], marker="D", color="#e0a000", linestyle="none", markersize=7,
                              markeredgecolor="k",
                              label=f"alpha-beta target ({ab['point']} {ab['alpha_deg']:.2f} deg, {ab['parameter_set']})"))
    notes = comparison.get("notes") or []
    if notes:
        fig.suptitle("\n".join(notes), fontsize=7, color="#a00000")
    fig.legend(handles=handles, loc="outside lower center", ncols=2, fontsize=7, framealpha=0.85)
    ax.set_xlim(view[0], view[1])
    ax.set_ylim(view[2], view[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    members = comparison.get("members_runout_angle_deg")
    n = members["members"] if members else 1
    title = f"hazard map: {setup.scene.name} ({n} members)"
    if "runout_angle_difference_deg" in comparison:
        title += f", runout angle difference {comparison['runout_angle_difference_deg']:+.2f} deg"
    ax.set_title(title, fontsize=10)
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi)
    return path
