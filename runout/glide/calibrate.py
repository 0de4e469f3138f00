"""Calibrate the basal slip coefficient β_s (and optionally the density) to a measured glide row.

In creeping flow the block obeys the Stokes equations with body force ρ g: the glide is set by the slip
law, U_g ≈ ρ g h sin θ t / β_s, and the creep by the viscosity, U_a − U_g ∝ ρ g h² sin θ t / μ_0. The
calibration iterates on these scalings (a fixed point; each evaluation is one glide run):

    β_s ← β_s · U_g,sim / U_g,target                       (β_s only)
    ρ   ← ρ · (U_a − U_g)_target / (U_a − U_g)_sim,   then β_s ← β_s · (ρ_new/ρ_old) · U_g,sim/U_g,target

until the fitted quantities match to ``tolerance``. Density and viscosity enter creeping flow only as
ρ/μ_0 and ρ/β_s, so fitting the density is the same as fitting the viscosity scale μ_0 = μ_p/r at fixed
density (the calibrated "density" may come out beyond snow: say so, it is a viscosity statement).

The settlement V_a is not fitted. An incompressible fluid settles only by spreading (about 0.6 mm on
the 12 mm block over 600 s at μ_p = 250); real snow compacts, and the paper's V_a = 3.1 mm is mostly
compaction, which this model cannot produce. Its residual is reported, never hidden; and a block that
reaches the downslope wall stops creeping freely, which caps U_a.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from runout.errors import InputError
from runout.glide.study import GlideSetup, run_glide


@dataclass
class Calibration:
    """Result of :func:`calibrate`."""

    mu_p: float
    target: dict
    fit_density: bool
    beta_s: float
    density: float
    converged: bool
    iterations: list
    run: object

    def residuals(self) -> dict:
        """Simulated minus target (mm) and relative to the target, for U_a, U_g, V_a."""
        sim = {"U_a_m": self.run.U_a, "U_g_m": self.run.U_g, "V_a_m": self.run.V_a}
        return {k: {"target_mm": 1e3 * self.target[k], "simulated_mm": 1e3 * sim[k],
                    "residual_mm": 1e3 * (sim[k] - self.target[k]),
                    "relative": (sim[k] - self.target[k]) / self.target[k]} for k in sim}

    def to_dict(self) -> dict:
        f = self.run.factors
        return {"mu_p_pa_s": self.mu_p, "fit": "beta_s and density" if self.fit_density else "beta_s",
                "beta_pa_s_per_m": self.beta_s, "density_kg_per_m3": self.density, "converged": self.converged,
                "iterations": self.iterations, "residuals": self.residuals(),
                "N": f.N if f else None, "K": f.K if f else None,
                "front_gap_mm": 1e3 * self.run.front_gap}


def _check_target(target: dict) -> dict:
    out = {}
    for key in ("U_a_m", "U_g_m", "V_a_m"):
        v = target.get(key)
        if v is None or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise InputError(f"calibration target {key} = {v!r}: expected a positive displacement (m)")
        out[key] = float(v)
    if out["U_a_m"] <= out["U_g_m"]:
        raise InputError(f"calibration target: U_a = {out['U_a_m']!r} must exceed U_g = {out['U_g_m']!r}")
    return out


def calibrate(setup: GlideSetup, target: dict, *, mu_p: float = 250.0, fit_density: bool = False,
              tolerance: float = 1e-3, max_iterations: int = 10, progress=None) -> Calibration:
    """Fit β_s (and the density) so that the run at ``mu_p`` reproduces ``target``'s U_g (and U_a).

    Parameters
    ----------
    setup : GlideSetup
        Starting point (its β_s and density are the first guess).
    target : dict
        ``U_a_m``, ``U_g_m``, ``V_a_m`` (m), e.g. :data:`runout.glide.study.PAPER_ROW`.
    mu_p : float
        Plastic viscosity of the row (Pa s).
    fit_density : bool
        Also fit the density to the creep U_a − U_g.
    tolerance : float
        Relative mismatch of the fitted quantities at which to stop.
    max_iterations : int
        Runs at most.
    """
    target = _check_target(target)
    base = setup.base_scene()
    snow = setup.snow()
    beta = setup.beta_pa_s_per_m if setup.beta_pa_s_per_m is not None else base.effects.wall_slip.beta_pa_s_per_m
    rho = setup.density_kg_per_m3 if setup.density_kg_per_m3 is not None else snow.density_kg_per_m3
    if beta <= 0:
        raise InputError("calibration: start from a positive beta_s (free slip has nothing to calibrate)")
    history, run, converged = [], None, False
    for it in range(max_iterations):
        trial = replace(setup, beta_pa_s_per_m=beta, density_kg_per_m3=rho)
        run = run_glide(trial.scene_for(mu_p), measure=setup.measure)
        if progress is not None:
            progress((it + 1) / max_iterations)
        creep_sim, creep_target = run.U_a - run.U_g, target["U_a_m"] - target["U_g_m"]
        err_g = run.U_g / target["U_g_m"] - 1.0
        err_c = creep_sim / creep_target - 1.0 if fit_density else 0.0
        history.append({"beta_pa_s_per_m": beta, "density_kg_per_m3": rho, "U_a_mm": 1e3 * run.U_a,
                        "U_g_mm": 1e3 * run.U_g, "V_a_mm": 1e3 * run.V_a, "relative_error_U_g": err_g,
                        "relative_error_creep": err_c if fit_density else None})
        if not run.finite or run.U_g <= 0 or creep_sim <= 0:
            break
        if abs(err_g) < tolerance and abs(err_c) < tolerance:
            converged = True
            break
        new_rho = rho * _clip(creep_target / creep_sim) if fit_density else rho
        beta = beta * (new_rho / rho) * _clip(run.U_g / target["U_g_m"])
        rho = new_rho
    return Calibration(mu_p, target, fit_density, history[-1]["beta_pa_s_per_m"],
                       history[-1]["density_kg_per_m3"], converged, history, run)


def _clip(ratio: float) -> float:
    """Limit one update to a factor 5 either way (robust far from the solution)."""
    return min(5.0, max(0.2, ratio))
