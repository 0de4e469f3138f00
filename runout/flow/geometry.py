r"""Cell geometry of the flow model: slope, metric and curvature of the terrain at the raster cells.

Cells are the nodes of the terrain's ``RasterModelGrid`` (area dx²). At each cell, from the terrain's
surface evaluator (the exact formula of an analytic surface, the bicubic sampler of a DEM; central
differences next to nodata):

.. math::

    c^2 = \cos^2\theta = \frac{1}{1 + z_x^2 + z_y^2}, \qquad
    g M = g\,(I - c^2 \nabla z\,\nabla z^{\mathsf T}),

the effective gravities ``g M_xx``, ``g M_yy``, ``g M_xy`` of the face problems and the cross terms, and
the Hessian of z (centrifugal terms). Walls: nodata and closed nodes.
"""

from __future__ import annotations

import numpy as np

from runout.flow import kernels as K


def cell_geometry(terrain, g: float = 9.81) -> tuple[np.ndarray, np.ndarray]:
    """``(geo, wall)``: geometry layers of shape (NGEO, nrows, ncols) and the wall mask (uint8).

    Rows run south to north (Landlab node order), columns west to east.
    """
    grid = terrain.grid
    shape = terrain.shape
    wall = terrain.nodata_mask.copy()
    wall |= np.asarray(grid.status_at_node == grid.BC_NODE_IS_CLOSED)
    z = np.asarray(grid.at_node["topographic__elevation"], dtype=float).copy()
    x, y = terrain.node_xy()
    sample = terrain.surface.evaluate(x, y)
    zx = np.asarray(sample.zx, float).copy()
    zy = np.asarray(sample.zy, float).copy()
    hxx = np.asarray(sample.zxx, float).copy()
    hxy = np.asarray(sample.zxy, float).copy()
    hyy = np.asarray(sample.zyy, float).copy()
    bad = (np.asarray(sample.status) != 0) & ~wall
    if bad.any():
        fx, fy = _differences(z.reshape(shape), wall.reshape(shape), terrain.cell_size_m)
        zx[bad], zy[bad] = fx.reshape(-1)[bad], fy.reshape(-1)[bad]
        hxx[bad] = hxy[bad] = hyy[bad] = 0.0
    for a in (zx, zy, hxx, hxy, hyy):
        a[wall | ~np.isfinite(a)] = 0.0
    hxx, hyy, hxy, hxym = _directional_hessian(z.reshape(shape), wall.reshape(shape) | bad.reshape(shape),
                                               terrain.cell_size_m, hxx, hyy, hxy)
    z[wall] = np.nanmax(z) if np.isfinite(z).any() else 0.0
    c2 = 1.0 / (1.0 + zx * zx + zy * zy)
    geo = np.empty((K.NGEO,) + shape)
    layers = {K.G_Z: z, K.G_C2: c2, K.G_COS: np.sqrt(c2), K.G_ZX: zx, K.G_ZY: zy, K.G_HXX: hxx,
              K.G_HXY: hxy, K.G_HYY: hyy, K.G_GXX: g * (1.0 - c2 * zx * zx),
              K.G_GYY: g * (1.0 - c2 * zy * zy), K.G_GXY: -g * c2 * zx * zy, K.G_HXYM: hxym}
    for k, v in layers.items():
        geo[k] = v.reshape(shape)
    _face_layers(geo, wall.reshape(shape), terrain.cell_size_m, g)
    _derived_layers(geo, wall.reshape(shape))
    return geo, wall.reshape(shape).astype(np.uint8)


def _directional_hessian(z, skip, dx, hxx, hyy, hxy):
    """Bed Hessian of the centrifugal term u·∇∇z·u, per quadrant of the flow direction: the quadratic form
    through the three-point second differences along x (d0), y (d90) and the quadrant's diagonal (d45
    for u v >= 0, d135 for u v < 0). Exact for quadratic beds, and zero along a straight V gully at 0, 45,
    90 or 135 degrees to the grid: the bicubic surface's Hessian mixes the gully's cross curvature into
    the direction along it once the gully is oblique (0.25 (1/m) along a 30-degree V at 45 degrees with 5 m
    cells, i.e. ten times g at 20 m/s). The bicubic values stay where a neighbour is a wall, outside the
    grid or unsampled. Returns flat (hxx, hyy, hxy, hxym)."""
    zz = np.where(skip, np.nan, z)
    p = np.pad(zz, 1, constant_values=np.nan)
    c = p[1:-1, 1:-1]
    d0 = (p[1:-1, 2:] - 2.0 * c + p[1:-1, :-2]) / dx ** 2
    d90 = (p[2:, 1:-1] - 2.0 * c + p[:-2, 1:-1]) / dx ** 2
    d45 = (p[2:, 2:] - 2.0 * c + p[:-2, :-2]) / (2.0 * dx ** 2)
    d135 = (p[2:, :-2] - 2.0 * c + p[:-2, 2:]) / (2.0 * dx ** 2)
    ok = (np.isfinite(d0) & np.isfinite(d90) & np.isfinite(d45) & np.isfinite(d135)).reshape(-1)
    hxx, hyy, hxy = hxx.copy(), hyy.copy(), hxy.copy()
    hxym = hxy.copy()
    hxx[ok] = d0.reshape(-1)[ok]
    hyy[ok] = d90.reshape(-1)[ok]
    hxy[ok] = (d45 - 0.5 * (d0 + d90)).reshape(-1)[ok]
    hxym[ok] = (0.5 * (d0 + d90) - d135).reshape(-1)[ok]
    return hxx, hyy, hxy, hxym


def _derived_layers(geo: np.ndarray, wall: np.ndarray) -> None:
    """Inverses and face coefficients the kernels would otherwise divide out per face and stage.

    ``G_IC2`` = 1 / c², ``G_IC2FX``/``G_IC2FY`` = 1 / c² of the east/north face, and the coefficient
    g M_nn / c² of each face of a cell (``G_KE``, ``G_KW``, ``G_KN``, ``G_KS``; the cell's own where the
    neighbour across that face is a wall or outside the grid), the same divisions the face fluxes use.
    """
    geo[K.G_IC2] = 1.0 / geo[K.G_C2]
    geo[K.G_IC2FX] = 1.0 / geo[K.G_C2FX]
    geo[K.G_IC2FY] = 1.0 / geo[K.G_C2FY]
    kcx = geo[K.G_GXX] / geo[K.G_C2]
    kcy = geo[K.G_GYY] / geo[K.G_C2]
    kfx = geo[K.G_GFX] / geo[K.G_C2FX]
    kfy = geo[K.G_GFY] / geo[K.G_C2FY]
    for layer, own in ((K.G_KE, kcx), (K.G_KW, kcx), (K.G_KN, kcy), (K.G_KS, kcy)):
        geo[layer] = own
    open_x = ~(wall[:, :-1] | wall[:, 1:])      # the face between (r, c) and (r, c + 1) joins two cells
    open_y = ~(wall[:-1, :] | wall[1:, :])
    geo[K.G_KE][:, :-1] = np.where(open_x, kfx[:, :-1], kcx[:, :-1])
    geo[K.G_KW][:, 1:] = np.where(open_x, kfx[:, :-1], kcx[:, 1:])
    geo[K.G_KN][:-1, :] = np.where(open_y, kfy[:-1, :], kcy[:-1, :])
    geo[K.G_KS][1:, :] = np.where(open_y, kfy[:-1, :], kcy[1:, :])


def _face_layers(geo: np.ndarray, wall: np.ndarray, dx: float, g: float) -> None:
    """Face metrics: the normal slope from the bed jump across the face, the tangential one averaged.

    East faces: s = (z[r, c+1] - z[r, c]) / dx; north faces: s = (z[r+1, c] - z[r, c]) / dx. Faces at the
    grid edge or next to a wall take the cell's own values.
    """
    z = geo[K.G_Z]
    for axis, (lc2, lg, ls, normal, tangent) in enumerate(((K.G_C2FX, K.G_GFX, K.G_SFX, K.G_ZX, K.G_ZY),
                                                          (K.G_C2FY, K.G_GFY, K.G_SFY, K.G_ZY, K.G_ZX))):
        sn = geo[normal].copy()
        st = geo[tangent].copy()
        if axis == 0:
            inner = ~(wall[:, :-1] | wall[:, 1:])
            jump = (z[:, 1:] - z[:, :-1]) / dx
            sn[:, :-1] = np.where(inner, jump, sn[:, :-1])
            st[:, :-1] = np.where(inner, 0.5 * (geo[tangent][:, :-1] + geo[tangent][:, 1:]), st[:, :-1])
        else:
            inner = ~(wall[:-1, :] | wall[1:, :])
            jump = (z[1:, :] - z[:-1, :]) / dx
            sn[:-1, :] = np.where(inner, jump, sn[:-1, :])
            st[:-1, :] = np.where(inner, 0.5 * (geo[tangent][:-1, :] + geo[tangent][1:, :]), st[:-1, :])
        c2 = 1.0 / (1.0 + sn * sn + st * st)
        geo[lc2] = c2
        geo[lg] = g * (1.0 - c2 * sn * sn)
        geo[ls] = sn


def grid_terrain(grid):
    """A :class:`dem_terrains.Terrain` of a bare Landlab grid (bicubic sampler of its elevations)."""
    from dem_terrains import BicubicSampler, Terrain
    from dem_terrains.raster import grid_transform

    z = grid.at_node["topographic__elevation"]
    nodata = np.isnan(z) | (grid.status_at_node == grid.BC_NODE_IS_CLOSED)
    return Terrain(grid, BicubicSampler.from_grid(grid), transform=grid_transform(grid), nodata_mask=nodata,
                   name="grid", source="landlab grid")


def _differences(z: np.ndarray, wall: np.ndarray, dx: float) -> tuple[np.ndarray, np.ndarray]:
    """Central differences of z, one-sided next to walls and edges, zero where both sides are walls."""
    zz = np.where(wall, np.nan, z)
    out = []
    for axis in (1, 0):
        plus = np.roll(zz, -1, axis)
        minus = np.roll(zz, 1, axis)
        if axis == 1:
            plus[:, -1] = np.nan
            minus[:, 0] = np.nan
        else:
            plus[-1, :] = np.nan
            minus[0, :] = np.nan
        central = (plus - minus) / (2 * dx)
        fwd = (plus - zz) / dx
        bwd = (zz - minus) / dx
        d = np.where(np.isfinite(central), central, np.where(np.isfinite(fwd), fwd, bwd))
        out.append(np.nan_to_num(d, nan=0.0))
    return out[0], out[1]
