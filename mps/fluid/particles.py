"""Particle arrays (struct of arrays) of the MPS solver.

Fluid particles come first, then wall particles (pressure unknowns), then dummy particles (number
density only), so that the pressure unknowns are the contiguous range ``[0, n_fluid + n_wall)`` and the
velocity unknowns ``[0, n_fluid)``. Wall and dummy particles carry the plane of the wall they stand
for (unit normal into the fluid and their depth behind it), a prescribed velocity and a slip flag;
these give the ghost velocities of the viscous terms (:mod:`mps.fluid.viscosity`).
"""

from __future__ import annotations

import numpy as np

FLUID = 0
WALL = 1
DUMMY = 2


_FIELDS = {
    # name: (per-dimension?, dtype)
    "x": (True, np.float64),
    "u": (True, np.float64),
    "x0": (True, np.float64),
    "p": (False, np.float64),
    "p_visc": (False, np.float64),
    "kind": (False, np.int8),
    "wall_normal": (True, np.float64),
    "wall_depth": (False, np.float64),
    "wall_velocity": (True, np.float64),
    "wall_slip": (False, np.int8),
    "marker": (False, np.int32),
}


class ParticleArrays:
    """Named per-particle arrays.

    Attributes
    ----------
    x, u, x0 : ndarray of shape (N, d)
        Positions (m), velocities (m/s), initial positions (m).
    p : ndarray of shape (N,)
        Pressure (Pa); meaningful for fluid and wall particles.
    p_visc : ndarray of shape (N,)
        The viscous (Stokes) part of the pressure carried into the predictor by the
        ``viscous_coupling`` of :mod:`mps.fluid.stages` (0 without it); included in ``p``.
    kind : ndarray of shape (N,), int8
        :data:`FLUID`, :data:`WALL` or :data:`DUMMY`.
    wall_normal : ndarray of shape (N, d)
        Unit normal of the wall plane, pointing into the fluid (zero for fluid).
    wall_depth : ndarray of shape (N,)
        Distance of a wall/dummy particle behind its wall plane (m, >= 0).
    wall_velocity : ndarray of shape (N, d)
        Prescribed velocity of wall/dummy particles (m/s); they move with it.
    wall_slip : ndarray of shape (N,), int8
        1 where the wall obeys the Navier slip law of the ``wall_slip`` effect (the bed), else 0.
    marker : ndarray of shape (N,), int32
        Tracer label (0: none); e.g. the sawdust column of the glide box.
    """

    def __init__(self, dim: int, arrays: dict[str, np.ndarray] | None = None):
        if dim not in (2, 3):
            raise ValueError(f"dim must be 2 or 3, got {dim}")
        self.dim = dim
        arrays = arrays or {}
        n = len(arrays["x"]) if "x" in arrays else 0
        for name, (vector, dtype) in _FIELDS.items():
            shape = (n, dim) if vector else (n,)
            value = arrays.get(name)
            value = np.zeros(shape, dtype=dtype) if value is None else np.array(value, dtype=dtype).reshape(shape)
            setattr(self, name, value)
        self._check_order()

    @classmethod
    def fields(cls) -> tuple[str, ...]:
        return tuple(_FIELDS)

    def __len__(self) -> int:
        return len(self.x)

    @property
    def n_fluid(self) -> int:
        return int(np.count_nonzero(self.kind == FLUID))

    @property
    def n_wall(self) -> int:
        return int(np.count_nonzero(self.kind == WALL))

    @property
    def n_dummy(self) -> int:
        return int(np.count_nonzero(self.kind == DUMMY))

    @property
    def n_unknowns(self) -> int:
        """Number of pressure unknowns (fluid + wall)."""
        return self.n_fluid + self.n_wall

    def as_dict(self) -> dict[str, np.ndarray]:
        return {name: getattr(self, name) for name in _FIELDS}

    def _check_order(self) -> None:
        if len(self.kind) and np.any(np.diff(self.kind) < 0):
            raise ValueError("particles must be ordered fluid, wall, dummy")

    @staticmethod
    def concatenate(parts: list["ParticleArrays"]) -> "ParticleArrays":
        """Join particle sets and sort them stably into fluid, wall, dummy order."""
        dim = parts[0].dim
        joined = {name: np.concatenate([getattr(p, name) for p in parts]) for name in _FIELDS}
        order = np.argsort(joined["kind"], kind="stable")
        return ParticleArrays(dim, {name: v[order] for name, v in joined.items()})

    def select(self, mask: np.ndarray) -> "ParticleArrays":
        """The particles where ``mask`` is true (order kept)."""
        return ParticleArrays(self.dim, {name: getattr(self, name)[mask] for name in _FIELDS})


def make_fluid(x: np.ndarray, marker: np.ndarray | None = None) -> ParticleArrays:
    """Fluid particles at rest at positions ``x`` of shape (N, d)."""
    x = np.asarray(x, dtype=np.float64)
    arrays = {"x": x, "x0": x.copy(), "kind": np.full(len(x), FLUID, dtype=np.int8)}
    if marker is not None:
        arrays["marker"] = marker
    return ParticleArrays(x.shape[1], arrays)


def make_wall(x: np.ndarray, normal: np.ndarray, depth: np.ndarray, kind: np.ndarray,
              velocity: np.ndarray | None = None, slip: np.ndarray | None = None) -> ParticleArrays:
    """Wall/dummy particles with their wall plane (normal into the fluid, depth behind the plane)."""
    x = np.asarray(x, dtype=np.float64)
    arrays = {"x": x, "x0": x.copy(), "kind": np.asarray(kind, dtype=np.int8),
              "wall_normal": normal, "wall_depth": depth}
    if velocity is not None:
        arrays["wall_velocity"] = velocity
        arrays["u"] = velocity
    if slip is not None:
        arrays["wall_slip"] = slip
    order = np.argsort(arrays["kind"], kind="stable")
    arrays = {k: np.asarray(v)[order] for k, v in arrays.items()}
    return ParticleArrays(x.shape[1], arrays)
