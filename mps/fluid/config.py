"""Numerical and physical settings of one MPS run, independent of scene files.

A :class:`SolverConfig` is what the stages read; :mod:`runout.adapters.mps` builds it from a validated scene, and
Python callers (the glide study, tests) can build it directly.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mps.fluid.weights import LatticeConstants


@dataclass
class SolverConfig:
    """Settings of a run.

    Attributes
    ----------
    dim : int
        2 or 3.
    l0 : float
        Particle spacing (m).
    density : float
        Fluid density (kg/m^3).
    periodic : tuple of bool
        Periodic axes (length ``dim``); ``box_lo``/``box_length`` give the periodic box.
    re_n_ratio, re_lap_ratio : float
        Radii of influence / l0 for number density and gradient, and for the Laplacian.
    courant : float
        Courant number (<= 0.2).
    dt_max : float
        Largest time step (s); the accuracy limit of creeping flow.
    viscosity_mode : {"auto", "explicit", "implicit"}
    diffusion_number : float
        Largest :math:`\\nu\\Delta t/l_0^2` of the explicit viscosity (auto switches to implicit above).
    threads : int
        Threads of the particle kernels; 0: one below :data:`SERIAL_BELOW` particles (parallel start-up
        costs more than it saves there), all above.
    """

    dim: int
    l0: float
    density: float
    periodic: tuple = (False, False)
    box_lo: tuple = (0.0, 0.0)
    box_length: tuple = (1.0, 1.0)
    re_n_ratio: float = 2.1
    re_lap_ratio: float = 3.1
    skin_ratio: float = 0.8
    courant: float = 0.2
    dt_max: float = 1e-3
    dt_initial: float | None = None
    viscosity_mode: str = "auto"
    diffusion_number: float = 0.2
    pressure_tol: float = 1e-8
    viscosity_tol: float = 1e-10
    max_iterations: int = 5000
    solver: str = "auto"
    amg_threshold: int = 5000
    wall_distance_min_ratio: float = 0.25
    front_axis: int = 0
    threads: int = 0
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.dim not in (2, 3):
            raise ValueError(f"dim must be 2 or 3, got {self.dim}")
        self.consts = LatticeConstants.build(self.dim, self.l0, self.re_n_ratio, self.re_lap_ratio)
        per = np.zeros(3, dtype=np.bool_)
        lo = np.zeros(3)
        length = np.ones(3)
        per[:self.dim] = self.periodic
        lo[:self.dim] = self.box_lo
        length[:self.dim] = self.box_length
        self.per, self.lo, self.box = per, lo, length

    @property
    def search_radius(self) -> float:
        return max(self.consts.re_n, self.consts.re_lap)

    @property
    def skin(self) -> float:
        return self.skin_ratio * self.l0

    @property
    def d_min(self) -> float:
        return self.wall_distance_min_ratio * self.l0
