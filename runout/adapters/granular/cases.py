"""The cases of the granular model: particles, walls and gravity of each ``[case]`` kind.

Frames: the slope cases work in the *slope frame* (x down the slope along the box floor, y across it,
z normal to the floor; in 2-D the x-z slice becomes the x-y plane), with gravity tilted by the slope
angle; :attr:`Setup.to_world` turns it back for figures (lip of the box at the world origin). The
terrain case works in world coordinates (z up). The other cases have a floor at z = 0 (y = 0 in 2-D).

The paper's Fig. 7 box (``surface_avalanche``, ``rolling_check``): floor 54.23 mm x 32 mm with back
and side walls, settled snow 47.34 x 28 x 10 mm on it and new snow 14.23 x 28 x 11 mm on top of its
upper end, a catch tray below the open lower end. The blocks are generated as random dense packings
(:mod:`mps.granular.packing`) inside temporary mould walls, settle with the box level for
``settle_time_s``, then the moulds vanish and gravity tilts (t = 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mps.granular import materials as M
from mps.granular.packing import draped_lattice, random_block
from mps.granular.walls import Wall, WallSet, plane, rectangle, to_slice
from runout.scene.terrain import build_terrain

DEFAULT_PACKING = {2: 0.80, 3: 0.58}


@dataclass
class Setup:
    """Everything a run needs besides the effects.

    Attributes
    ----------
    positions, velocity, spin : ndarray of shape (N, 3)
    radius : ndarray of shape (N,)
    material : ndarray of shape (N,), int
    walls : WallSet
        Permanent walls first, then the moulds (removed at t = 0).
    mould_walls : int
        Number of mould walls at the end of ``walls``.
    gravity_direction : ndarray of shape (3,)
        Unit vector of gravity after t = 0.
    settle_direction : ndarray of shape (3,)
        Unit vector of gravity while settling.
    settle_time_s : float
    drop_height_m : float
        Largest fall height in the scene (for the speed scale).
    to_world : tuple (R, offset)
        ``x_world = R x + offset``.
    downslope : ndarray of shape (3,)
        Direction the front position is measured along.
    lip_m : float or None
        Down-slope coordinate of the box lip (slope cases).
    terrain : object or None
        Terrain evaluator (terrain case).
    info : dict
        Case figures for the summary.
    """

    positions: np.ndarray
    radius: np.ndarray
    material: np.ndarray
    walls: WallSet
    gravity_direction: np.ndarray
    velocity: np.ndarray | None = None
    spin: np.ndarray | None = None
    mould_walls: int = 0
    settle_direction: np.ndarray | None = None
    settle_time_s: float = 0.0
    drop_height_m: float = 0.0
    to_world: tuple = field(default_factory=lambda: (np.eye(3), np.zeros(3)))
    downslope: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    lip_m: float | None = None
    terrain: object = None
    info: dict = field(default_factory=dict)


def materials_of(scene) -> tuple[M.Material, ...]:
    return tuple(M.Material(name, v.density_kg_per_m3, v.diameter_m, v.diameter_spread)
                 for name, v in scene.materials.items())


def _vec(values, dimension: int) -> np.ndarray:
    """A slope-frame 3-D vector (x, y, z) as a model vector (x, z, 0 in 2-D)."""
    v = np.asarray(values, dtype=float)
    return v.copy() if dimension == 3 else np.array([v[0], v[2], 0.0])


def build_case(scene, table: M.PairTable, rng: np.random.Generator, *, gravity: float = 0.0,
               normal_law: str | None = None) -> Setup:
    """The :class:`Setup` of ``scene.case``.

    ``gravity`` (m/s^2) and ``normal_law`` (None: no contacts) come from the scene's effects; a particle
    resting on a floor starts at its equilibrium overlap under them.
    """
    kind = scene.case.kind
    dimension = scene.numerics.dimension
    mats = {m.name: m for m in table.materials}
    if kind in ("surface_avalanche", "rolling_check"):
        return slope_box(scene.case, mats, table, dimension, rng)
    if kind == "single_particle":
        return single_particle(scene, mats, table, dimension, gravity, normal_law)
    if kind == "particle_pair":
        return particle_pair(scene.case, mats, table, dimension)
    if kind == "repose":
        return repose(scene.case, mats, table, dimension, rng)
    if kind == "terrain":
        return terrain_case(scene, mats, table, rng)
    raise AssertionError(kind)


# -- the paper's box ---------------------------------------------------------------------------------
def slope_rotation(slope_deg: float) -> np.ndarray:
    """Rows: the slope-frame axes in world coordinates (x down the slope, y across, z floor normal)."""
    t = math.radians(slope_deg)
    return np.array([[math.cos(t), 0.0, -math.sin(t)], [0.0, 1.0, 0.0], [math.sin(t), 0.0, math.cos(t)]])


def box_walls(case, dimension: int) -> tuple[list[Wall], list[Wall]]:
    """Permanent walls (box, tray) and mould walls of the slope box, in the model frame."""
    length, width, height = case.box_length_m, case.box_width_m, case.wall_height_m
    walls3 = [
        rectangle([0.5 * length, 0.5 * width, 0.0], [0, 0, 1], [1, 0, 0], 0.5 * length, 0.5 * width, name="floor"),
        rectangle([0.0, 0.5 * width, 0.5 * height], [1, 0, 0], [0, 1, 0], 0.5 * width, 0.5 * height, name="back"),
        rectangle([0.5 * length, 0.0, 0.5 * height], [0, 1, 0], [1, 0, 0], 0.5 * length, 0.5 * height, name="side_0"),
        rectangle([0.5 * length, width, 0.5 * height], [0, -1, 0], [1, 0, 0], 0.5 * length, 0.5 * height,
                  name="side_1"),
    ]
    rot = slope_rotation(case.slope_deg)
    lip = np.array([length, 0.0, 0.0])
    back_x = -length * rot[0, 0]                       # world X of the box's lower back corner
    x0, x1 = back_x - case.tray_margin_m, case.tray_length_m
    y0, y1 = -case.tray_margin_m, width + case.tray_margin_m
    z0, h = -case.tray_drop_m, case.tray_wall_height_m
    world = [
        ([0.5 * (x0 + x1), 0.5 * (y0 + y1), z0], [0, 0, 1], [1, 0, 0], 0.5 * (x1 - x0), 0.5 * (y1 - y0), "tray_floor"),
        ([x0, 0.5 * (y0 + y1), z0 + 0.5 * h], [1, 0, 0], [0, 1, 0], 0.5 * (y1 - y0), 0.5 * h, "tray_back"),
        ([x1, 0.5 * (y0 + y1), z0 + 0.5 * h], [-1, 0, 0], [0, 1, 0], 0.5 * (y1 - y0), 0.5 * h, "tray_end"),
        ([0.5 * (x0 + x1), y0, z0 + 0.5 * h], [0, 1, 0], [1, 0, 0], 0.5 * (x1 - x0), 0.5 * h, "tray_side_0"),
        ([0.5 * (x0 + x1), y1, z0 + 0.5 * h], [0, -1, 0], [1, 0, 0], 0.5 * (x1 - x0), 0.5 * h, "tray_side_1"),
    ]
    for c, n, u, a, b, name in world:
        walls3.append(rectangle(rot @ np.asarray(c, float) + lip, rot @ np.asarray(n, float),
                                rot @ np.asarray(u, float), a, b, name=name))
    moulds3 = []
    c = case.clearance_m
    y_lo = 0.5 * (width - case.lower_width_m)
    blocks = [("lower", 0.0, case.lower_height_m, case.lower_length_m, case.lower_width_m)]
    if case.upper_length_m > 0:
        blocks.append(("upper", case.lower_height_m, case.upper_height_m, case.upper_length_m, case.upper_width_m))
    for name, z_lo, thick, blen, bwid in blocks:
        y_lo = 0.5 * (width - bwid)
        zc, hz = z_lo + 0.5 * thick, 0.5 * thick
        moulds3 += [
            rectangle([c, 0.5 * width, zc], [1, 0, 0], [0, 1, 0], 0.5 * bwid, hz, name=f"mould_{name}_back"),
            rectangle([c + blen, 0.5 * width, zc], [-1, 0, 0], [0, 1, 0], 0.5 * bwid, hz, name=f"mould_{name}_front"),
            rectangle([c + 0.5 * blen, y_lo, zc], [0, 1, 0], [1, 0, 0], 0.5 * blen, hz, name=f"mould_{name}_side_0"),
            rectangle([c + 0.5 * blen, y_lo + bwid, zc], [0, -1, 0], [1, 0, 0], 0.5 * blen, hz,
                      name=f"mould_{name}_side_1"),
        ]
    if dimension == 3:
        return walls3, moulds3
    keep = [s for s in (to_slice(w) for w in walls3) if s is not None]
    moulds = [s for s in (to_slice(w) for w in moulds3) if s is not None]
    return keep, moulds


def slope_box(case, mats, table, dimension: int, rng) -> Setup:
    """The paper's Fig. 7 box (see the module docstring)."""
    phi = case.packing_fraction or DEFAULT_PACKING[dimension]
    c = case.clearance_m
    width = case.box_width_m
    pos, rad, mat = [], [], []
    blocks = [(case.lower_material, 0.0, case.lower_height_m, case.lower_length_m, case.lower_width_m)]
    if case.upper_length_m > 0:
        blocks.append((case.upper_material, case.lower_height_m, case.upper_height_m, case.upper_length_m,
                       case.upper_width_m))
    counts = {}
    for name, z_lo, thick, blen, bwid in blocks:
        m = mats[name]
        y_lo = 0.5 * (width - bwid)
        if dimension == 3:
            lo, hi = [c, y_lo, z_lo], [c + blen, y_lo + bwid, z_lo + thick]
        else:
            lo, hi = [c, z_lo], [c + blen, z_lo + thick]
        x, r = random_block(rng, lo, hi, m.diameter_m, m.diameter_spread, phi)
        pos.append(x)
        rad.append(r)
        mat.append(np.full(len(r), table.index(name)))
        counts[name] = counts.get(name, 0) + len(r)
    walls, moulds = box_walls(case, dimension)
    rot = slope_rotation(case.slope_deg)
    theta = math.radians(case.slope_deg)
    top = case.lower_height_m + (case.upper_height_m if case.upper_length_m > 0 else 0.0)
    drop = case.box_length_m * math.sin(theta) + top * math.cos(theta) + case.tray_drop_m
    positions = _pad(np.concatenate(pos))
    gravity = _vec([math.sin(theta), 0.0, -math.cos(theta)], dimension)
    settle = gravity.copy()
    to_world_r = rot.T if dimension == 3 else rot.T[:, [0, 2, 1]]
    offset = -rot.T @ np.array([case.box_length_m, 0.0, 0.0])
    info = {"particles_per_material": counts, "packing_fraction": phi, "slope_deg": case.slope_deg}
    return Setup(positions=positions, radius=np.concatenate(rad), material=np.concatenate(mat),
                 walls=WallSet(walls + moulds), mould_walls=len(moulds), gravity_direction=gravity,
                 settle_direction=settle, settle_time_s=case.settle_time_s, drop_height_m=drop,
                 to_world=(to_world_r, offset), downslope=np.array([1.0, 0.0, 0.0]), lip_m=case.box_length_m,
                 info=info)


def _pad(x: np.ndarray) -> np.ndarray:
    out = np.zeros((len(x), 3))
    out[:, :x.shape[1]] = x
    return out


# -- small cases -------------------------------------------------------------------------------------
def equilibrium_overlap(table: M.PairTable, a: int, mass: float, radius: float, weight: float, law: str) -> float:
    """Overlap under a static load ``weight`` against a wall (linear or Hertz spring)."""
    p = table.values[a, table.wall_index]
    if law == "hertz":
        return (weight / (p[M.HERTZ_COEF] * math.sqrt(radius))) ** (2.0 / 3.0)
    return weight / (p[M.KN_CONST] + p[M.KN_PER_MASS] * mass)


def single_particle(scene, mats, table, dimension: int, g: float, law: str | None) -> Setup:
    """One particle on an optional floor (slope-frame coordinates, floor at z = 0)."""
    case = scene.case
    m = mats[case.material]
    a = table.index(case.material)
    radius = 0.5 * m.diameter_m
    mass = float(M.particle_mass(m.density_kg_per_m3, radius, dimension))
    theta = math.radians(case.slope_deg)
    if case.height_m is not None:
        height = case.height_m
    elif case.floor and law is not None:
        height = radius - equilibrium_overlap(table, a, mass, radius, mass * g * math.cos(theta), law)
    else:
        height = radius
    position = _vec([0.0, 0.0, height], dimension)
    velocity = _vec([case.speed_along_slope_m_per_s, 0.0, case.speed_normal_m_per_s], dimension)
    spin = np.array([0.0, case.spin_rad_per_s, 0.0]) if dimension == 3 else np.array([0.0, 0.0, -case.spin_rad_per_s])
    walls = []
    if case.floor:
        walls = [plane(np.zeros(3), _vec([0.0, 0.0, 1.0], dimension), name="floor")]
    return Setup(positions=position[None, :], radius=np.array([radius]), material=np.array([a]),
                 velocity=velocity[None, :], spin=spin[None, :], walls=WallSet(walls),
                 gravity_direction=_vec([math.sin(theta), 0.0, -math.cos(theta)], dimension),
                 drop_height_m=max(height, 0.0),
                 info={"mass_kg": mass, "radius_m": radius, "initial_height_m": height})


def particle_pair(case, mats, table, dimension: int) -> Setup:
    """Two equal particles approaching head on along x."""
    m = mats[case.material]
    a = table.index(case.material)
    r = 0.5 * m.diameter_m
    half = r + 0.5 * case.gap_m
    x = np.array([[-half, 0.0, 0.0], [half, 0.0, 0.0]])
    v = np.array([[0.5 * case.approach_speed_m_per_s, 0, 0], [-0.5 * case.approach_speed_m_per_s, 0, 0]])
    return Setup(positions=x, radius=np.array([r, r]), material=np.array([a, a]), velocity=v, walls=WallSet(),
                 gravity_direction=_vec([0.0, 0.0, -1.0], dimension), drop_height_m=0.0,
                 info={"radius_m": r})


def repose(case, mats, table, dimension: int, rng) -> Setup:
    """A column of grains released on a rough floor; it collapses into a pile."""
    m = mats[case.material]
    phi = case.packing_fraction or DEFAULT_PACKING[dimension]
    w, h = case.column_width_m, case.column_height_m
    if dimension == 3:
        x, r = random_block(rng, [-0.5 * w, -0.5 * w, 0.0], [0.5 * w, 0.5 * w, h], m.diameter_m, m.diameter_spread, phi)
    else:
        x, r = random_block(rng, [-0.5 * w, 0.0], [0.5 * w, h], m.diameter_m, m.diameter_spread, phi)
    up = _vec([0.0, 0.0, 1.0], dimension)
    if case.floor_width_m is None:
        walls = [plane(np.zeros(3), up, name="floor")]
        drop = h
    else:
        half = 0.5 * case.floor_width_m
        if dimension == 3:
            base = rectangle(np.zeros(3), up, [1, 0, 0], half, half, name="base_plate")
        else:
            base = Wall(np.zeros(3), up, np.array([1.0, 0.0, 0.0]), half, 0.0, name="base_plate")
        walls = [base, plane(-h * up, up, name="catch_floor")]
        drop = 2 * h
    return Setup(positions=_pad(x), radius=r, material=np.full(len(r), table.index(case.material)),
                 walls=WallSet(walls), gravity_direction=_vec([0.0, 0.0, -1.0], dimension), drop_height_m=drop,
                 info={"particles": len(r), "packing_fraction": phi})


def terrain_case(scene, mats, table, rng) -> Setup:
    """A release block draped on a window of a terrain height field (world frame, z up)."""
    case = scene.case
    terrain = build_terrain(scene.terrain)
    surface = terrain.surface
    m = mats[case.material]
    wx0, wx1, wy0, wy1 = case.window_m
    rx0, rx1, ry0, ry1 = case.release_m
    x, r = draped_lattice(rng, (rx0, ry0), (rx1, ry1), case.release_thickness_m, m.diameter_m,
                          m.diameter_spread, surface)
    walls = []
    if case.window_walls:
        walls = [plane([wx0, 0, 0], [1, 0, 0], name="window_x0"), plane([wx1, 0, 0], [-1, 0, 0], name="window_x1"),
                 plane([0, wy0, 0], [0, 1, 0], name="window_y0"), plane([0, wy1, 0], [0, -1, 0], name="window_y1")]
    gx, gy = np.meshgrid(np.linspace(wx0, wx1, 41), np.linspace(wy0, wy1, 41))
    z = surface.evaluate(gx, gy).z
    drop = float(np.nanmax(x[:, 2]) - np.nanmin(z))
    return Setup(positions=x, radius=r, material=np.full(len(r), table.index(case.material)), walls=WallSet(walls),
                 gravity_direction=np.array([0.0, 0.0, -1.0]), drop_height_m=drop, terrain=surface,
                 info={"particles": len(r), "terrain": terrain.name})
