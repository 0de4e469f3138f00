"""Scene builders and measurements shared by the stability tests (``from stab_helpers import ...``).

Kernel specialisations are compiled once per (terrain kernel, effect set) in the point-mass model and
once per law combination in the granular model, so the point-mass cases share one effect set
(:data:`PM_EFFECTS`) on two terrain kernels (the analytic valley and a DEM through the bicubic
sampler), and the granular cases use one law combination.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from runout.scene.load import validate

G = 9.81


# -- files --------------------------------------------------------------------------------------------
def write_dem(path: Path, z_nodes: np.ndarray, spacing_m: float, x0_m: float = 0.0, y0_m: float = 0.0) -> Path:
    """Node elevations (Landlab order: row 0 at the bottom, NaN = nodata) as a GeoTIFF, pixel centres on nodes."""
    import rasterio

    from dem_terrains.raster import node_transform

    nrows, _ = z_nodes.shape
    raster = np.flipud(np.asarray(z_nodes, dtype="float64"))
    with rasterio.open(path, "w", driver="GTiff", height=nrows, width=raster.shape[1], count=1, dtype="float64",
                       transform=node_transform(x0_m, y0_m, spacing_m, nrows), nodata=-9999.0) as dst:
        dst.write(np.where(np.isnan(raster), -9999.0, raster), 1)
    return path


# -- point mass ---------------------------------------------------------------------------------------
#: the paper's valley (physics.md 1.1): walls 450 m above the thalweg 150 m from it (slope atan 6 = 80.5 deg)
VALLEY = {"kind": "parabolic_valley", "length_m": 500.0, "width_m": 300.0, "slope_deg": 30.0,
          "curvature_per_m": 0.04, "spacing_m": 10.0}


def pm_effects(mu=0.25, B=1.0e4, C=1500.0, alpha_e=0.0, alpha_d=0.0, epsilon=0.3, mass_share=0.0,
               interval_m=10.0) -> dict:
    """The one effect set of these tests: friction with curvature, B V + C V^2, entrainment, spreading.

    Spreading with ``interval_m`` longer than the path never branches (a single point).
    """
    return {"friction": {"mu": mu}, "curvature": {}, "viscous_drag": {"B_N_s_per_m": B},
            "turbulent_drag": {"C_kg_per_m": C},
            "entrainment": {"alpha_e_kg_per_m": alpha_e, "alpha_d_kg_per_s": alpha_d},
            "spreading": {"interval_m": interval_m, "epsilon": epsilon, "mass_share": mass_share,
                          "max_points": 40}}


def pm_scene(terrain: dict, effects: dict, start: dict, numerics: dict | None = None):
    data = {"model": "pointmass", "terrain": terrain, "effects": effects, "start": start}
    if numerics is not None:
        data["numerics"] = numerics
    return validate(data)


def pm_run(scene):
    from runout.pointmass.simulation import run_path

    return run_path(scene)


# -- MPS ----------------------------------------------------------------------------------------------
def fluid_energy(sim) -> float:
    """Kinetic plus potential energy of the fluid, :math:`\\sum m(|u|^2/2 - g\\cdot x)` (J; per m in 2-D)."""
    nf = sim.n_fluid
    mass = sim.config.density * sim.config.l0 ** sim.config.dim
    x, u = sim.particles.x[:nf], sim.particles.u[:nf]
    return float(mass * (0.5 * np.sum(u * u) - np.sum(x @ sim.gravity)))


def potential_energy(sim) -> float:
    mass = sim.config.density * sim.config.l0 ** sim.config.dim
    return float(-mass * np.sum(sim.particles.x[:sim.n_fluid] @ sim.gravity))


def volume_strain(sim) -> float:
    """Mean :math:`n_i/n_0 - 1` of the fluid particles with a full neighbourhood (the bulk's volumetric
    strain: MPS holds the particle number density at :math:`n_0`)."""
    from mps.core.neighbors import neighbor_csr
    from mps.fluid import operators as ops

    c, p, d = sim.config, sim.particles, sim.config.dim
    indptr, indices = neighbor_csr(p.x, c.consts.re_n * (1 + 1e-9), periodic=list(c.per[:d]),
                                   box_lo=list(c.lo[:d]), box=list(c.box[:d]))
    n = np.zeros(len(p))
    count = np.zeros(len(p), dtype=np.int64)
    ops.number_density(p.x, indptr, indices, c.consts.re_n, c.per, c.box, sim.n_fluid, n, count)
    bulk = count[:sim.n_fluid] >= c.consts.count0
    return float(np.mean(n[:sim.n_fluid][bulk]) / c.consts.n0 - 1.0)


class StepLog:
    """Per-step figures of an MPS run: the Courant number the controller chose (start velocity), the one
    the step actually ran with (end velocity, and largest displacement), energy, fluid count, finiteness.

    Call :meth:`step` instead of ``sim.step``; ``after(sim)`` (the grid case's band update) runs after
    each step.
    """

    def __init__(self, sim, after=None):
        self.sim, self.after = sim, after
        self.e0 = fluid_energy(sim)
        self.pe0 = potential_energy(sim)
        self.n0 = sim.n_fluid
        self.rows = []
        self.finite = True

    def step(self, t_end=None) -> float:
        sim = self.sim
        l0 = sim.config.l0
        v_start = sim.max_speed()
        x_start = sim.particles.x[:sim.n_fluid].copy()
        dt = sim.step(t_end)
        if self.after is not None:
            self.after(sim)
        p = sim.particles
        nf = sim.n_fluid
        moved = np.linalg.norm(p.x[:nf] - x_start, axis=1).max() / l0 if nf == len(x_start) else np.nan
        self.finite &= bool(np.all(np.isfinite(p.x)) and np.all(np.isfinite(p.u)) and np.all(np.isfinite(p.p)))
        self.rows.append((sim.t, dt, dt * v_start / l0, dt * sim.max_speed() / l0, moved, fluid_energy(sim),
                          potential_energy(sim), nf))
        return dt

    def run(self, t_end: float, max_steps: int = 100000) -> None:
        while self.sim.t < t_end * (1 - 1e-12) and len(self.rows) < max_steps:
            self.step(t_end)

    @property
    def table(self) -> np.ndarray:
        return np.array(self.rows, dtype=float)

    def figures(self) -> dict:
        """Largest Courant numbers, energy growth over the released energy, fluid count change."""
        t = self.table
        released = max(self.pe0 - float(t[:, 6].min()), 0.0)
        return {"steps": len(t), "courant_chosen_max": float(t[:, 2].max()), "courant_used_max": float(t[:, 3].max()),
                "displacement_max_l0": float(np.nanmax(t[:, 4])), "energy_growth_J": float(t[:, 5].max() - self.e0),
                "released_J": released, "fluid_count_change": int(t[:, 7].min() - self.n0),
                "retries": int(self.sim.totals.get("step_retries", 0))}
