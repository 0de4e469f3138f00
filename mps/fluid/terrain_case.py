r"""The ``grid`` case: fluid seeded from a release-depth field on a Landlab grid, on a terrain wall.

Terrain wall
------------
A hillside must not need millions of wall particles, so the terrain is a *band*: columns of wall and
dummy particles along the local terrain normal, only under and around the fluid, grown by tiles as the
fluid moves (:meth:`GridSetup.after_step`).

In 3-D the columns stand on a regular lattice of spacing :math:`l_0` laid in the best-fit plane of
the terrain under the release and projected onto the terrain along the plane normal (Newton's method
on the surface evaluator of ``dem_terrains``), so on planar and gently curved ground the wall particles
keep the spacing :math:`l_0` along the surface (a lattice in map coordinates would stretch it by
:math:`1/\cos\theta`); ground that turns by an angle :math:`\phi` from that plane stretches it by
:math:`1/\cos\phi`, so the 3-D band needs terrain within about 60 degrees of the release plane. In 2-D
the columns stand at equal arc length :math:`l_0` along the terrain profile (:class:`TerrainFrame`
integrates :math:`\sigma(s) = \int\sqrt{1 + z'^2}\,ds` on a fine table), which keeps the spacing
whatever the profile does: a projection along the release-line normal put the columns 2.9 l0 apart on
an 80 degree counter-slope below a 30 degree release, and a window whose far end rises projected back
behind the release, so the band stopped short and the fluid fell through the terrain. Column :math:`c` with foot point :math:`F_c` and unit normal
:math:`n_c` holds the particles :math:`F_c - (k + \tfrac12) l_0 n_c`, k = 0 (wall, pressure unknown)
... layers - 1 (dummy); their wall plane is the tangent plane at :math:`F_c`, so the ghost velocities
and the Navier slip of :mod:`mps.fluid.operators` apply unchanged. Fluid particles sit on the same columns at
:math:`F_c + (k + \tfrac12) l_0 n_c` for :math:`k < \mathrm{round}(h(F_c)/l_0)`, with h the
slope-normal release depth interpolated bilinearly from ``snow__release_depth``. A settling phase
(``numerics.settling_steps``) relaxes the packing before release.

Only tiles of ``TILE`` x ``TILE`` columns within ``wall_margin_m`` of the fluid footprint exist; a tile
is added when the fluid comes near it. Fluid that leaves the window is removed and counted
(``removed_fluid_particles``), and so is fluid found more than l0 below the terrain surface, which has
passed through the wall layer (also counted in ``fluid_below_terrain``: the band did not resolve the
ground there, e.g. a bend of radius below about 5 l0).

2-D runs in the vertical plane of a profile line on the grid: coordinates (s, z) with s the distance
from the line's start.
"""

from __future__ import annotations

import itertools

import numpy as np

from mps.fluid.cases import CaseSetup
from mps.fluid.geometry import wall_layers
from mps.fluid.particles import DUMMY, WALL, ParticleArrays, make_fluid, make_wall

#: columns per tile edge
TILE = 8


def _bilinear(grid, values: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of a node field of a RasterModelGrid (NaN outside)."""
    nrows, ncols = grid.shape
    dx = grid.dx
    x0, y0 = grid.xy_of_lower_left
    table = np.asarray(values, dtype=float).reshape(nrows, ncols)
    fx = (np.asarray(x) - x0) / dx
    fy = (np.asarray(y) - y0) / dx
    i = np.clip(np.floor(fx).astype(int), 0, ncols - 2)
    j = np.clip(np.floor(fy).astype(int), 0, nrows - 2)
    tx = fx - i
    ty = fy - j
    out = (table[j, i] * (1 - tx) * (1 - ty) + table[j, i + 1] * tx * (1 - ty)
           + table[j + 1, i] * (1 - tx) * ty + table[j + 1, i + 1] * tx * ty)
    inside = (fx >= -1e-9) & (fx <= ncols - 1 + 1e-9) & (fy >= -1e-9) & (fy <= nrows - 1 + 1e-9)
    return np.where(inside, out, np.nan)


class TerrainFrame:
    """Map between simulation coordinates and the terrain, and the column lattice.

    Parameters
    ----------
    surface : evaluator
        ``surface.evaluate(x, y)`` -> (z, zx, zy, ..., status) (dem_terrains protocol).
    dim : int
    line : tuple or None
        2-D: ``(start, end)`` of the profile on the grid; simulation x is the distance s from start.
    """

    #: samples of the 2-D arc-length table per spacing l0 along the surface
    PROFILE_SAMPLES = 8

    def __init__(self, surface, dim: int, l0: float, line=None):
        self.surface = surface
        self.dim = dim
        self.l0 = float(l0)
        if dim == 2:
            a, b = np.asarray(line[0], dtype=float), np.asarray(line[1], dtype=float)
            length = float(np.hypot(*(b - a)))
            if length <= 0:
                raise ValueError("profile_start_m and profile_end_m must differ")
            self.start, self.direction, self.length = a, (b - a) / length, length
            self._profile_table()

    def _profile_table(self) -> None:
        """2-D: arc length :math:`\\sigma(s) = \\int_0^s \\sqrt{1 + z'^2}\\,ds` on a table along the line.

        The table spacing is ``l0 / (PROFILE_SAMPLES (1 + max |z'|))``, so that every table interval is
        shorter than ``l0 / PROFILE_SAMPLES`` along the surface; the integral is the trapezoid rule of
        the exact slope. Invalid samples (outside, nodata) count their horizontal length.
        """
        coarse = np.linspace(0.0, self.length, int(np.ceil(self.length / self.l0 * self.PROFILE_SAMPLES)) + 1)
        _, grad, ok = self.height(coarse)
        steep = float(np.max(np.abs(grad[ok, 0]))) if np.any(ok) else 0.0
        n = int(np.ceil(self.length / self.l0 * self.PROFILE_SAMPLES * (1.0 + steep))) + 1
        s = np.linspace(0.0, self.length, n)
        z, grad, ok = self.height(s)
        stretch = np.where(ok, np.sqrt(1.0 + grad[:, 0] ** 2), 1.0)
        sigma = np.concatenate([[0.0], np.cumsum(0.5 * (stretch[1:] + stretch[:-1]) * np.diff(s))])
        self.profile_s, self.profile_z, self.profile_ok, self.profile_sigma = s, z, ok, sigma
        self._profile_tree = None

    def arc_length(self, s) -> np.ndarray:
        """2-D: arc length along the terrain from the line's start to the point below ``s`` (m)."""
        return np.interp(np.asarray(s, dtype=float), self.profile_s, self.profile_sigma)

    def nearest_arc_length(self, x: np.ndarray) -> np.ndarray:
        """2-D: arc length of the terrain point (table vertex) nearest to points ``x`` (N, 2)."""
        # lazy for start-up speed: scipy loads only when this runs
        from scipy.spatial import cKDTree

        if self._profile_tree is None:
            valid = self.profile_ok & np.isfinite(self.profile_z)
            pts = np.column_stack([self.profile_s[valid], self.profile_z[valid]])
            self._profile_tree = (cKDTree(pts), self.profile_sigma[valid])
        tree, sigma = self._profile_tree
        _, k = tree.query(np.asarray(x, dtype=float).reshape(-1, 2))
        return sigma[k]

    # -- terrain in simulation coordinates --------------------------------------------------------
    def map_xy(self, horizontal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Grid (x, y) of simulation horizontal coordinates (shape (N,) in 2-D, (N, 2) in 3-D)."""
        if self.dim == 2:
            s = np.asarray(horizontal, dtype=float).reshape(-1)
            return self.start[0] + s * self.direction[0], self.start[1] + s * self.direction[1]
        h = np.asarray(horizontal, dtype=float).reshape(-1, 2)
        return h[:, 0], h[:, 1]

    def height(self, horizontal):
        """``(z, gradient (N, d-1), ok)`` of the terrain below simulation horizontal coordinates."""
        x, y = self.map_xy(horizontal)
        sample = self.surface.evaluate(x, y)
        ok = np.asarray(sample.status) == 0
        if self.dim == 2:
            grad = (sample.zx * self.direction[0] + sample.zy * self.direction[1])[:, None]
        else:
            grad = np.column_stack([sample.zx, sample.zy])
        return np.asarray(sample.z, dtype=float), grad, ok

    def normals(self, grad: np.ndarray) -> np.ndarray:
        """Upward unit normals :math:`(-\\nabla z, 1)/\\sqrt{1 + |\\nabla z|^2}`."""
        n = np.column_stack([-grad, np.ones(len(grad))])
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    # -- lattice ----------------------------------------------------------------------------------
    def fit_plane(self, horizontal: np.ndarray) -> None:
        """Best-fit plane (line) of the terrain over ``horizontal`` points; sets origin and axes."""
        z, _, ok = self.height(horizontal)
        h = np.asarray(horizontal, dtype=float).reshape(len(z), -1)[ok]
        z = z[ok]
        if len(z) == 0:
            raise ValueError("the release lies outside the terrain")
        design = np.column_stack([np.ones(len(z)), h])
        coef = np.linalg.lstsq(design, z, rcond=None)[0]
        slope = coef[1:]
        centre = h.mean(axis=0)
        self.origin = np.concatenate([centre, [coef[0] + slope @ centre]])
        tangents = []
        for a in range(self.dim - 1):
            t = np.zeros(self.dim)
            t[a] = 1.0
            t[-1] = slope[a]
            for u in tangents:
                t -= (t @ u) * u
            tangents.append(t / np.linalg.norm(t))
        self.tangents = np.array(tangents)
        normal = np.zeros(self.dim)
        normal[:-1] = -slope
        normal[-1] = 1.0
        self.normal = normal / np.linalg.norm(normal)
        if self.dim == 2:
            self.sigma0 = float(self.arc_length(centre[0]))

    def feet(self, index: np.ndarray):
        """Foot points, normals and validity of the columns with lattice ``index`` (N, d-1).

        2-D: the foot of column k lies at arc length :math:`\\sigma_0 + (k + \\tfrac12) l_0` along the
        profile (:math:`\\sigma_0` below the release centre); 3-D: the lattice point in the release
        plane projected onto the terrain along the plane normal.
        """
        if self.dim == 2:
            sigma = self.sigma0 + (np.asarray(index, dtype=float).reshape(-1) + 0.5) * self.l0
            s = np.interp(sigma, self.profile_sigma, self.profile_s)
            z, grad, ok = self.height(s)
            inside = (sigma >= 0.0) & (sigma <= self.profile_sigma[-1])
            return np.column_stack([s, z]), self.normals(grad), ok & inside & np.isfinite(z)
        q = self.origin + ((np.asarray(index, dtype=float) + 0.5) * self.l0) @ self.tangents
        t = np.zeros(len(q))
        ok = np.ones(len(q), dtype=bool)
        for _ in range(30):
            p = q + t[:, None] * self.normal
            z, grad, ok = self.height(p[:, :-1])
            f = p[:, -1] - z
            df = self.normal[-1] - np.sum(grad * self.normal[None, :-1], axis=1)
            step = np.where(ok, f / df, 0.0)
            t -= step
            if np.all(np.abs(step) < 1e-10 * max(self.l0, 1.0)):
                break
        p = q + t[:, None] * self.normal
        z, grad, ok = self.height(p[:, :-1])
        p[:, -1] = np.where(ok, z, p[:, -1])
        return p, self.normals(grad), ok & np.isfinite(z)

    def lattice_coordinates(self, x: np.ndarray) -> np.ndarray:
        """Lattice coordinates (in spacings) of points ``x`` (N, d): in the plane frame (3-D), along the
        profile at the nearest terrain point (2-D)."""
        if self.dim == 2:
            return ((self.nearest_arc_length(x) - self.sigma0) / self.l0 - 0.5)[:, None]
        return ((np.asarray(x) - self.origin) @ self.tangents.T) / self.l0 - 0.5


class GridSetup(CaseSetup):
    """:class:`CaseSetup` of the ``grid`` case, with the terrain band that grows with the flow."""

    def attach(self, sim) -> None:
        self.sim = sim

    def state(self) -> dict:
        return {"grid_tiles": np.array(sorted(self.tiles), dtype=np.int64).reshape(-1, self.frame.dim - 1),
                "grid_removed": int(self.removed), "grid_below": int(self.below)}

    def restore(self, state: dict) -> None:
        self.tiles = {tuple(int(v) for v in t) for t in np.asarray(state["grid_tiles"]).reshape(-1, self.frame.dim - 1)}
        self.removed = int(state["grid_removed"])
        self.below = int(state.get("grid_below", 0))
        self.info["tiles"] = len(self.tiles)

    def needed_tiles(self, x_fluid: np.ndarray) -> set:
        lat = self.frame.lattice_coordinates(x_fluid)
        margin = self.margin / self.frame.l0
        lo = np.floor((lat.min(axis=0) - margin) / TILE).astype(int)
        hi = np.floor((lat.max(axis=0) + margin) / TILE).astype(int)
        ranges = [range(max(lo[a], self.tile_lo[a]), min(hi[a], self.tile_hi[a]) + 1) for a in range(len(lo))]
        return set(itertools.product(*ranges))

    def after_step(self, sim) -> None:
        if sim.step_count % self.update_steps:
            return
        p, nf = sim.particles, sim.n_fluid
        if nf == 0:
            return
        horizontal = p.x[:nf, :-1]
        z, grad, ok = self.frame.height(horizontal)
        x, y = self.frame.map_xy(horizontal)
        inside = ok & (x >= self.window[0]) & (x <= self.window[1]) & (y >= self.window[2]) & (y <= self.window[3])
        # fluid more than l0 below the surface has passed the wall layer: it left through the terrain
        below = ok & ((p.x[:nf, -1] - z) / np.sqrt(1.0 + np.sum(grad * grad, axis=1)) < -self.frame.l0)
        changed = False
        if np.any(below) or not np.all(inside):
            keep = np.ones(len(p), dtype=bool)
            keep[:nf] = inside & ~below
            self.removed += int(np.count_nonzero(~keep[:nf]))
            self.below += int(np.count_nonzero(below))
            particles = p.select(keep)
            changed = True
        else:
            particles = p
        new = self.needed_tiles(particles.x[:particles.n_fluid]) - self.tiles
        if new:
            walls = self.build_tiles(sorted(new))
            self.tiles |= new
            particles = ParticleArrays.concatenate([particles, walls]) if len(walls) else particles
            changed = True
        if changed:
            sim.replace_particles(particles)
            self.info["tiles"] = len(self.tiles)
            self.info["removed_fluid_particles"] = self.removed
            self.info["fluid_below_terrain"] = self.below

    def build_tiles(self, tiles) -> ParticleArrays:
        index = []
        for tile in tiles:
            axes = [range(t * TILE, (t + 1) * TILE) for t in tile]
            index += list(itertools.product(*axes))
        index = np.array(index, dtype=float).reshape(-1, self.frame.dim - 1)
        feet, normals, ok = self.frame.feet(index)
        x, y = self.frame.map_xy(feet[:, :-1])
        ok &= (x >= self.window[0]) & (x <= self.window[1]) & (y >= self.window[2]) & (y <= self.window[3])
        return terrain_walls(feet[ok], normals[ok], self.frame.l0, self.layers)


def terrain_walls(feet: np.ndarray, normals: np.ndarray, l0: float, layers: int) -> ParticleArrays:
    """Wall (first layer) and dummy columns below the foot points along the normals; the bed slips."""
    depth = (np.arange(layers) + 0.5) * l0
    x = (feet[:, None, :] - depth[None, :, None] * normals[:, None, :]).reshape(-1, feet.shape[1])
    normal = np.repeat(normals, layers, axis=0)
    d = np.tile(depth, len(feet))
    kind = np.tile(np.where(np.arange(layers) == 0, WALL, DUMMY), len(feet)).astype(np.int8)
    return make_wall(x, normal, d, kind, slip=np.ones(len(x), dtype=np.int8))


def grid_case(dim: int, l0: float, re_max: float, *, terrain, xmin_m: float, xmax_m: float, ymin_m: float,
              ymax_m: float, profile_start_m=None, profile_end_m=None, wall_margin_m: float | None = None,
              wall_update_steps: int = 10) -> GridSetup:
    """Seed fluid from ``snow__release_depth`` of ``terrain.grid`` inside the window; build the band.

    Parameters
    ----------
    terrain : object
        ``terrain.grid`` (RasterModelGrid with ``snow__release_depth`` at nodes) and ``terrain.surface``
        (evaluator); a ``dem_terrains.Terrain`` has both.
    """
    grid = terrain.grid
    if "snow__release_depth" not in grid.at_node:
        raise ValueError("the grid has no snow__release_depth field (add a [release])")
    depth = np.asarray(grid.at_node["snow__release_depth"], dtype=float)
    frame = TerrainFrame(terrain.surface, dim, l0, (profile_start_m, profile_end_m) if dim == 2 else None)
    window = (xmin_m, xmax_m, ymin_m, ymax_m)
    # sample the release where it may lie, on the window, at half the spacing l0: the fluid lattice runs
    # along the (inclined) release plane, where map steps of l0 are 1/cos(slope) lattice steps and skipped
    # every few columns (13 % of the columns at 30 degrees)
    step = 0.5 * l0
    if dim == 2:
        s = np.arange(0.5 * step, frame.length, step)
        x, y = frame.map_xy(s)
        h = _bilinear(grid, depth, x, y)
        inside = (x >= xmin_m) & (x <= xmax_m) & (y >= ymin_m) & (y <= ymax_m)
        released = s[inside & (np.nan_to_num(h) > 0)][:, None]
    else:
        xs = np.arange(xmin_m + 0.5 * step, xmax_m, step)
        ys = np.arange(ymin_m + 0.5 * step, ymax_m, step)
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        h = _bilinear(grid, depth, gx.ravel(), gy.ravel())
        released = np.column_stack([gx.ravel(), gy.ravel()])[np.nan_to_num(h) > 0]
    if len(released) == 0:
        raise ValueError("no release depth inside the window (or on the profile line)")
    frame.fit_plane(released)
    # lattice range of the window (2-D: the whole profile, by arc length)
    if dim == 2:
        lat = ((np.array([0.0, frame.profile_sigma[-1]]) - frame.sigma0) / l0 - 0.5)[:, None]
    else:
        corners = np.array([[xmin_m, ymin_m], [xmax_m, ymin_m], [xmin_m, ymax_m], [xmax_m, ymax_m]])
        zc, _, _ = frame.height(corners)
        pts = np.column_stack([corners, np.nan_to_num(zc, nan=frame.origin[-1])])
        lat = frame.lattice_coordinates(pts)
    tile_lo = np.floor(lat.min(axis=0) / TILE).astype(int) - 1
    tile_hi = np.floor(lat.max(axis=0) / TILE).astype(int) + 1
    # fluid columns on the lattice under the release
    plane_pts = np.column_stack([released, frame.origin[-1] + (released - frame.origin[:-1]) @ (
        -frame.normal[:-1] / frame.normal[-1])])
    if dim == 2:
        lat_release = np.round((frame.arc_length(released[:, 0]) - frame.sigma0) / l0 - 0.5).astype(int)[:, None]
    else:
        lat_release = np.round(frame.lattice_coordinates(plane_pts)).astype(int)
    lat_release = np.unique(lat_release, axis=0)
    feet, normals, ok = frame.feet(lat_release)
    fx, fy = frame.map_xy(feet[:, :-1])
    hr = _bilinear(grid, depth, fx, fy)
    layers_fluid = np.where(ok, np.round(np.nan_to_num(hr) / l0), 0).astype(int)
    cols = np.flatnonzero(layers_fluid > 0)
    if len(cols) == 0:
        raise ValueError(f"the release is thinner than half a spacing l0 = {l0:g} m everywhere")
    fluid_x = np.concatenate([feet[c] + ((np.arange(layers_fluid[c]) + 0.5) * l0)[:, None] * normals[c]
                              for c in cols])
    fluid = make_fluid(fluid_x)
    setup = GridSetup(fluid, (False,) * dim, (0.0,) * dim, (1.0,) * dim, _down(dim),
                      {"window_m": list(window), "release_columns": int(len(cols)),
                       "fluid_particles_seeded": int(len(fluid_x))})
    setup.frame = frame
    setup.window = window
    setup.layers = wall_layers(re_max)
    setup.margin = wall_margin_m if wall_margin_m is not None else 12 * l0
    setup.update_steps = int(wall_update_steps)
    setup.tile_lo, setup.tile_hi = tile_lo, tile_hi
    setup.removed = 0
    setup.below = 0
    setup.tiles = setup.needed_tiles(fluid.x)
    walls = setup.build_tiles(sorted(setup.tiles))
    setup.particles = ParticleArrays.concatenate([fluid, walls])
    setup.info["tiles"] = len(setup.tiles)
    setup.info["terrain_wall_particles"] = int(len(walls))
    return setup


def _down(dim: int) -> np.ndarray:
    g = np.zeros(dim)
    g[-1] = -1.0
    return g
