"""Case builders: the particles and frame of each verification and application geometry.

Each builder takes plain numbers (m, degrees) and returns a :class:`CaseSetup`; :mod:`runout.adapters.mps` maps
the ``[case]`` section onto them and turns their ``ValueError`` into one-line scene errors. Slope cases
(``film``, ``glide_box``) run in slope-aligned axes: x down the slope, the last axis normal to the bed,
gravity :math:`g(\\sin\\theta, [0,] -\\cos\\theta)`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mps.fluid.geometry import box_walls, cell_count, fluid_block, rotation_to_slope, wall_layers
from mps.fluid.particles import ParticleArrays


@dataclass
class CaseSetup:
    """Particles and frame of a case.

    Attributes
    ----------
    particles : ParticleArrays
    periodic : tuple of bool
    box_lo, box_length : tuple of float
        Periodic box (only the periodic axes matter).
    gravity_direction : ndarray of shape (d,)
        Unit vector (or zero) the ``gravity`` effect acts along.
    info : dict
        Case numbers echoed into the summary (e.g. the column width of the dam break).
    """

    particles: ParticleArrays
    periodic: tuple
    box_lo: tuple
    box_length: tuple
    gravity_direction: np.ndarray
    info: dict = field(default_factory=dict)


def _down(dim: int) -> np.ndarray:
    g = np.zeros(dim)
    g[-1] = -1.0
    return g


def _check_periodic(length: float, l0: float, radius: float, what: str) -> None:
    if length < 2.0 * radius:
        raise ValueError(f"{what} = {length:g} m is shorter than twice the search radius "
                         f"({2 * radius:g} m); make it longer")


def _box(dim: int, lengths: list[float], depth: float | None):
    """Lower/upper corners of a box of horizontal extents ``lengths`` (x[, y]) and vertical ``depth``."""
    hi = list(lengths[:dim - 1]) + [depth]
    return [0.0] * dim, hi


def tank(dim: int, l0: float, re_max: float, *, tank_length: float, tank_width: float | None,
         wall_height: float, water: tuple, slip_bed: bool = False) -> ParticleArrays:
    """Open-topped tank [0, L] x [0, W] x [0, H] with the water block ``water = (lo, hi)`` inside."""
    lengths = [tank_length] + ([tank_width] if dim == 3 else [])
    lo, hi = _box(dim, lengths, wall_height)
    walled = [(True, True)] * (dim - 1) + [(True, False)]
    slip = [(dim - 1, 0)] if slip_bed else []
    walls = box_walls(lo, hi, l0, wall_layers(re_max), walled, slip_faces=slip)
    fluid = fluid_block(*water, l0)
    return ParticleArrays.concatenate([fluid, walls])


def hydrostatic(dim: int, l0: float, re_max: float, *, tank_width_m: float, water_depth_m: float,
                tank_depth_m: float | None = None, wall_height_m: float | None = None) -> CaseSetup:
    """Still water of depth H in an open tank (benchmarks.md: p = rho g (H - y))."""
    width3 = tank_depth_m if dim == 3 else None
    if dim == 3 and width3 is None:
        raise ValueError("tank_depth_m is needed in 3-D")
    wall_h = wall_height_m if wall_height_m is not None else water_depth_m + 4 * l0
    if wall_h < water_depth_m:
        raise ValueError(f"wall_height_m = {wall_h:g} m is below the water depth {water_depth_m:g} m")
    cell_count(wall_h, l0, "wall_height_m")
    hi = [tank_width_m] + ([width3] if dim == 3 else []) + [water_depth_m]
    parts = tank(dim, l0, re_max, tank_length=tank_width_m, tank_width=width3, wall_height=wall_h,
                 water=([0.0] * dim, hi))
    return CaseSetup(parts, (False,) * dim, (0.0,) * dim, (1.0,) * dim, _down(dim),
                     {"water_depth_m": water_depth_m, "tank_width_m": tank_width_m})


def dam_break(dim: int, l0: float, re_max: float, *, column_width_m: float, column_height_m: float,
              tank_length_m: float, tank_height_m: float | None = None,
              tank_depth_m: float | None = None) -> CaseSetup:
    """Water column a x 2a at the left wall of a tank 4a long (Martin & Moyce 1952; Koshizuka & Oka 1996)."""
    if column_width_m >= tank_length_m:
        raise ValueError(f"column_width_m = {column_width_m:g} m must be less than tank_length_m = "
                         f"{tank_length_m:g} m")
    if dim == 3 and tank_depth_m is None:
        raise ValueError("tank_depth_m is needed in 3-D")
    wall_h = tank_height_m if tank_height_m is not None else column_height_m + 4 * l0
    if wall_h < column_height_m:
        raise ValueError(f"tank_height_m = {wall_h:g} m is below the column height {column_height_m:g} m")
    cell_count(column_width_m, l0, "column_width_m")
    cell_count(wall_h, l0, "tank_height_m")
    hi = [column_width_m] + ([tank_depth_m] if dim == 3 else []) + [column_height_m]
    parts = tank(dim, l0, re_max, tank_length=tank_length_m, tank_width=tank_depth_m, wall_height=wall_h,
                 water=([0.0] * dim, hi))
    return CaseSetup(parts, (False,) * dim, (0.0,) * dim, (1.0,) * dim, _down(dim),
                     {"column_width_m": column_width_m, "column_height_m": column_height_m,
                      "tank_length_m": tank_length_m})


def _periodic_slab(dim: int, l0: float, search_radius: float, length_m: float, width_m: float | None,
                   height_m: float):
    """Periodic lengths (length, and width in 3-D) checked against the search radius, and the box
    ``lo, hi`` of a slab ``height_m`` thick across the last axis."""
    if dim == 3 and width_m is None:
        raise ValueError("width_m is needed in 3-D")
    _check_periodic(length_m, l0, search_radius, "length_m")
    if dim == 3:
        _check_periodic(width_m, l0, search_radius, "width_m")
    lengths = [length_m] + ([width_m] if dim == 3 else [])
    lo, hi = _box(dim, lengths, height_m)
    return lengths, lo, hi


def channel(dim: int, l0: float, re_max: float, search_radius: float, *, gap_m: float, length_m: float,
            width_m: float | None = None, top_velocity=None) -> ParticleArrays:
    """Fluid between plates at 0 and ``gap_m``, periodic along the other axes."""
    lengths, lo, hi = _periodic_slab(dim, l0, search_radius, length_m, width_m, gap_m)
    walled = [(False, False)] * (dim - 1) + [(True, True)]
    velocity = {(dim - 1, 1): top_velocity} if top_velocity is not None else None
    walls = box_walls(lo, hi, l0, wall_layers(re_max), walled, face_velocity=velocity)
    return ParticleArrays.concatenate([fluid_block(lo, hi, l0), walls]), lengths


def couette(dim: int, l0: float, re_max: float, search_radius: float, *, gap_m: float, length_m: float,
            wall_speed_m_per_s: float, width_m: float | None = None) -> CaseSetup:
    """Transient Couette flow: the upper plate moves at u0 along x from t = 0."""
    top = np.zeros(dim)
    top[0] = wall_speed_m_per_s
    parts, lengths = channel(dim, l0, re_max, search_radius, gap_m=gap_m, length_m=length_m,
                             width_m=width_m, top_velocity=top)
    periodic = (True,) * (dim - 1) + (False,)
    return CaseSetup(parts, periodic, (0.0,) * dim, tuple(lengths) + (1.0,), _down(dim),
                     {"gap_m": gap_m, "wall_speed_m_per_s": wall_speed_m_per_s})


def poiseuille(dim: int, l0: float, re_max: float, search_radius: float, *, gap_m: float,
               length_m: float, width_m: float | None = None) -> CaseSetup:
    """Body-force Poiseuille flow between fixed plates; the ``gravity`` effect is the force along +x."""
    parts, lengths = channel(dim, l0, re_max, search_radius, gap_m=gap_m, length_m=length_m, width_m=width_m)
    periodic = (True,) * (dim - 1) + (False,)
    g = np.zeros(dim)
    g[0] = 1.0
    return CaseSetup(parts, periodic, (0.0,) * dim, tuple(lengths) + (1.0,), g, {"gap_m": gap_m})


def film(dim: int, l0: float, re_max: float, search_radius: float, *, thickness_m: float, length_m: float,
         slope_deg: float, width_m: float | None = None) -> CaseSetup:
    """Film of thickness h on an infinite incline (periodic along the slope), bed = slip face."""
    lengths, lo, hi = _periodic_slab(dim, l0, search_radius, length_m, width_m, thickness_m)
    walled = [(False, False)] * (dim - 1) + [(True, False)]
    walls = box_walls(lo, hi, l0, wall_layers(re_max), walled, slip_faces=[(dim - 1, 0)])
    parts = ParticleArrays.concatenate([fluid_block(lo, hi, l0), walls])
    periodic = (True,) * (dim - 1) + (False,)
    return CaseSetup(parts, periodic, (0.0,) * dim, tuple(lengths) + (1.0,),
                     rotation_to_slope(dim, slope_deg, 1.0), {"thickness_m": thickness_m, "slope_deg": slope_deg})


def glide_box(dim: int, l0: float, re_max: float, *, box_length_m: float, box_width_m: float,
              box_depth_m: float, block_length_m: float, block_width_m: float, block_height_m: float,
              slope_deg: float, upslope_gap_m: float | None = None) -> CaseSetup:
    """The paper's glide scene (physics.md §4.3): a snow block in an open box tilted by the slope.

    Box 80 x 64 x 15 mm, block 60 x 56 x 12 mm, 30 degrees; in 2-D the slice along the slope through
    the block centre. The block is centred across the box and, unless ``upslope_gap_m`` is given,
    along it. The column of particles through the block centre is marked (``marker = 1``) as the
    sawdust tracer of the glide study.
    """
    if block_length_m > box_length_m:
        raise ValueError(f"block_length_m = {block_length_m:g} m exceeds box_length_m = {box_length_m:g} m")
    if block_height_m > box_depth_m:
        raise ValueError(f"block_height_m = {block_height_m:g} m exceeds box_depth_m = {box_depth_m:g} m")
    if dim == 3 and block_width_m > box_width_m:
        raise ValueError(f"block_width_m = {block_width_m:g} m exceeds box_width_m = {box_width_m:g} m")
    gap = (box_length_m - block_length_m) / 2 if upslope_gap_m is None else upslope_gap_m
    if gap < 0 or gap + block_length_m > box_length_m + 1e-12:
        raise ValueError(f"upslope_gap_m = {gap:g} m does not fit the block in the box")
    lengths = [box_length_m] + ([box_width_m] if dim == 3 else [])
    lo, hi = _box(dim, lengths, box_depth_m)
    walled = [(True, True)] * (dim - 1) + [(True, False)]
    walls = box_walls(lo, hi, l0, wall_layers(re_max), walled, slip_faces=[(dim - 1, 0)])
    blo = [gap] + ([(box_width_m - block_width_m) / 2] if dim == 3 else []) + [0.0]
    bhi = [gap + block_length_m] + ([(box_width_m + block_width_m) / 2] if dim == 3 else []) + [block_height_m]
    names = ("block_length_m", "block_width_m")[:dim - 1] + ("block_height_m",)
    for a in range(dim):
        cell_count(bhi[a] - blo[a], l0, names[a])
        if blo[a] > 0:
            cell_count(blo[a], l0, "block offset in the box (upslope_gap_m, or the centring gap)")
    fluid = fluid_block(blo, bhi, l0)
    centre = [(blo[a] + bhi[a]) / 2 for a in range(dim - 1)]
    column = np.ones(len(fluid), dtype=bool)
    for a in range(dim - 1):
        d = np.abs(fluid.x[:, a] - centre[a])
        column &= d <= d.min() + 1e-9 * l0
        # take one line of particles: the lower index side when the centre falls between two
        coords = np.unique(np.round(fluid.x[column, a] / l0, 6))
        if len(coords) > 1:
            column &= np.isclose(fluid.x[:, a] / l0, coords[0])
    fluid.marker[column] = 1
    parts = ParticleArrays.concatenate([fluid, walls])
    return CaseSetup(parts, (False,) * dim, (0.0,) * dim, (1.0,) * dim,
                     rotation_to_slope(dim, slope_deg, 1.0),
                     {"slope_deg": slope_deg, "block_height_m": block_height_m,
                      "block_length_m": block_length_m, "tracer_particles": int(column.sum())})
