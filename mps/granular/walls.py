"""Wall primitives: rectangles (planes when infinite, segments in 2-D), boxes and trays.

A wall is the rectangle ``c + s u + t w`` (``|s| <= a``, ``|t| <= b``) with unit normal ``n = u x w``
pointing into the domain; a particle touches its closest point, so edges and corners act as such.
In 2-D (the x-y plane) a wall is a segment: ``w`` is the z axis and ``b = 0``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mps.granular.contact import WALL_COLUMNS


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    length = np.linalg.norm(v)
    if not length > 0:
        raise ValueError(f"zero vector {v}")
    return v / length


@dataclass(frozen=True)
class Wall:
    """One wall rectangle.

    Attributes
    ----------
    center, normal, u : ndarray of shape (3,)
        Centre (m), unit normal into the domain, first in-plane axis.
    half_u, half_w : float
        Half extents along ``u`` and ``w = normal x u`` (m); ``inf`` for an unbounded direction.
    material : str
        Material name for the pair table (``"wall"`` by default).
    name : str
    """

    center: np.ndarray
    normal: np.ndarray
    u: np.ndarray
    half_u: float
    half_w: float
    material: str = "wall"
    name: str = ""

    @property
    def w(self) -> np.ndarray:
        return np.cross(self.normal, self.u)

    def row(self) -> np.ndarray:
        out = np.empty(WALL_COLUMNS)
        out[0:3] = self.center
        out[3:6] = self.u
        out[6:9] = self.w
        out[9] = self.half_u
        out[10] = self.half_w
        out[11:14] = self.normal
        return out

    def corners(self) -> np.ndarray:
        """The four corners (finite walls only), for drawing."""
        u, w = self.u * self.half_u, self.w * self.half_w
        return np.array([self.center - u - w, self.center + u - w, self.center + u + w, self.center - u + w])


def rectangle(center, normal, u, half_u, half_w, material="wall", name="") -> Wall:
    """A rectangle; ``u`` is made orthogonal to ``normal``."""
    normal = _unit(normal)
    u = np.asarray(u, dtype=float)
    u = _unit(u - np.dot(u, normal) * normal)
    return Wall(np.asarray(center, dtype=float), normal, u, float(half_u), float(half_w), material, name)


def plane(point, normal, material="wall", name="") -> Wall:
    """An unbounded plane through ``point``."""
    normal = _unit(normal)
    trial = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    return rectangle(point, normal, trial, np.inf, np.inf, material, name)


def to_slice(wall: Wall) -> Wall | None:
    """The 2-D slice (x, z -> x, y) of a 3-D wall whose normal has no y component, else None."""
    if abs(wall.normal[1]) > 1e-12:
        return None
    in_plane, half = (wall.u, wall.half_u) if abs(wall.u[1]) < 1e-12 else (wall.w, wall.half_w)
    c = wall.center
    u = _unit([in_plane[0], in_plane[2], 0.0])
    normal = _unit([wall.normal[0], wall.normal[2], 0.0])
    return Wall(np.array([c[0], c[2], 0.0]), normal, u, float(half), 0.0, wall.material, wall.name)


class WallSet:
    """The walls of a scene and their material indices.

    Parameters
    ----------
    walls : sequence of Wall
    """

    def __init__(self, walls=()):
        self.walls = list(walls)

    def __len__(self) -> int:
        return len(self.walls)

    def __iter__(self):
        return iter(self.walls)

    def array(self) -> np.ndarray:
        """Shape (W, 14) rows for the kernels."""
        if not self.walls:
            return np.zeros((0, WALL_COLUMNS))
        return np.array([w.row() for w in self.walls])

    def materials(self, table) -> np.ndarray:
        """Material index of every wall in ``table`` (a :class:`~mps.granular.materials.PairTable`)."""
        return np.array([table.index(w.material) for w in self.walls] or [0], dtype=np.int64)
