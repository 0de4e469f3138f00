"""The record of one glide-box run (what :mod:`runout.glide.study` computes and
:mod:`runout.glide.cache` stores)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from runout.glide.factors import GlideFactors


@dataclass
class GlideRun:
    """One glide-box run: displacements, factors, diagnostics and the particles for the figures.

    Attributes
    ----------
    mu_p, mu_0, beta_s, density, l0, slope_deg, t_end : float
        What ran (Pa s, Pa s, Pa s/m, kg/m^3, m, degrees, s).
    U_a, U_g, V_a : float
        Tracer displacements (m).
    factors : GlideFactors or None
        None where eqs (9)-(11) do not apply (no settlement, no creep).
    history : ndarray of shape (steps + 1, 4)
        ``t, U_a, U_g, V_a`` after each step.
    front_gap : float
        Distance from the block front to the downslope wall plane at the end (m); 0 means contact.
    yielded_fraction : float
        Share of particles whose viscosity left the unyielded branch μ_0 at the end.
    """

    mu_p: float
    mu_0: float
    beta_s: float
    density: float
    l0: float
    dimension: int
    slope_deg: float
    t_end: float
    U_a: float
    U_g: float
    V_a: float
    measure: str
    factors: GlideFactors | None
    factor_error: str | None
    steps: int
    particles: int
    fluid_particles: int
    wall_s: float
    step_s: float
    front_gap: float
    yielded_fraction: float
    max_speed: float
    finite: bool
    history: np.ndarray
    x0: np.ndarray
    x: np.ndarray
    marker: np.ndarray
    walls: np.ndarray
    sim: object = None

    def row(self) -> dict:
        """The run's Table 2 row (lengths in mm)."""
        f = self.factors
        return {
            "mu_p_pa_s": self.mu_p, "mu_0_pa_s": self.mu_0, "U_a_mm": 1e3 * self.U_a, "U_g_mm": 1e3 * self.U_g,
            "V_a_mm": 1e3 * self.V_a, "tan_beta": f.tan_beta if f else float("nan"),
            "N": f.N if f else float("nan"), "K": f.K if f else float("nan"),
            "front_gap_mm": 1e3 * self.front_gap, "yielded_fraction": self.yielded_fraction,
            "steps": self.steps, "wall_s": self.wall_s,
        }
