r"""Accuracy ladders of the point-mass model (``runout/pointmass``).

Time step (fixed-step RK4, and the tolerance of the error-controlled Dormand-Prince 5(4)) against the
closed forms of physics.md §2.4 on a constant slope, and terrain grid spacing against the same run on the
analytic terrain:

* **PCM speed** (b = 0, c = D/M): :math:`V(t) = V_t \tanh(t V_t c)`, :math:`V_t = \sqrt{\alpha_g/c}`,
  30° slope, μ = 0.2, c = 1e-3 1/m, from rest, 40 s. Error: :math:`\max_n |V_n - V(t_n)|` over the steps.
* **B + C stop** on level ground from 30 m/s (μ = 0.2, b = 0.1 1/s, c = 0.005 1/m):
  :math:`s_{stop} = \ln(1 + (b V_0 + c V_0^2)/A)/(2c) - (b/2c) t_{stop}`. Error: :math:`|s - s_{stop}|`.
* **Growing mass** (M = M0 + k s, R = μ M g cos θ + C V²): V²(s) of physics.md §2.4, 40 s.
  Error: :math:`\max_n |V_n - V(s_n)|`.
* **Dormand-Prince tolerance** on the PCM speed (largest step 10 s, the schema limit, so that the tolerance, not the
  step limit, sets the steps).
* **DEM spacing**: a spherical bowl (``bowl``, R = 300 m; z = R - sqrt(R² - r²), smooth and not a
  polynomial) written as a GeoTIFF at 40, 20, 10, 5 m and read back through the bicubic sampler
  (Keys' cubic convolution, which reproduces quadratics exactly: on the quadratic valley the DEM error
  would be round-off, so the valley shows nothing). A mass thrown across the bowl's side at 15 m/s
  slides, turns and stops (Coulomb μ = 0.3, c = 0.002 1/m, RK4 at dt = 2 ms). Error: the largest
  difference of the speeds of the DEM run and the analytic-terrain run at equal times (m/s); the
  distance between their final positions is reported too (it converges at the same rate but less
  regularly: where a mass comes to rest depends on the last turn). RK4 at the same dt on both, so that the difference is the terrain's
  (on the DEM the right-hand side jumps at cell edges, where the second derivatives of the bicubic
  surface jump; that costs RK4 its order and floors the difference at O(dt²), which is why the step is
  small here).

Wall times are those of the kernel call alone (best of several, compilation excluded, path recording
off): what a user pays per run once the kernel is compiled.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from dem_terrains import Terrain
from runout.accuracy.ladder import Ladder, Rung, best_of
from runout.pointmass import layout as L
from runout.pointmass.simulation import run_path
from runout.scene.load import validate
from runout.scene.terrain import analytic_surface_classes

G = 9.81
START = {"x_m": 10.0, "y_m": 100.0, "mass_kg": 1e5}
#: the effect set of the DEM-spacing ladder (friction + drag through the bicubic sampler)
DEM_EFFECTS = {"friction": {"mu": 0.3}, "turbulent_drag": {"c_per_unit_mass_per_m": 0.002}}
BOWL = {"kind": "bowl", "radius_m": 300.0, "length_m": 800.0, "width_m": 800.0, "centre_x_m": 400.0,
        "centre_y_m": 400.0}
BOWL_START = {"x_m": 600.0, "y_m": 400.0, "mass_kg": 1e5, "speed_mps": 10.0, "direction_deg": 90.0}

DT_LADDER = (2.0, 1.0, 0.5, 0.25, 0.125)
STOP_DT_LADDER = (1.0, 0.5, 0.25, 0.125)
RTOL_LADDER = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)
SPACING_LADDER = (40.0, 20.0, 10.0, 5.0)


def plane(slope_deg: float, length_m: float = 8000.0, width_m: float = 200.0) -> dict:
    """An inclined plane dipping in +x: a parabolic valley with zero curvature (valley line y = W/2)."""
    return {"kind": "parabolic_valley", "length_m": length_m, "width_m": width_m, "slope_deg": slope_deg,
            "curvature_per_m": 0.0, "spacing_m": 100.0}


def closed_form_effects(mu=0.0, b=0.0, c=0.0, C=None, alpha_e=0.0) -> dict:
    """Friction, viscous and turbulent drag (per unit mass, or C as a force) and entrainment."""
    turbulent = {"C_kg_per_m": C} if C is not None else {"c_per_unit_mass_per_m": c}
    return {"friction": {"mu": mu}, "viscous_drag": {"b_per_unit_mass_per_s": b}, "turbulent_drag": turbulent,
            "entrainment": {"alpha_e_kg_per_m": alpha_e}}


def pointmass_scene(terrain: dict, effects: dict, start: dict, numerics: dict | None = None):
    """A validated point-mass scene from parts (no release: the start is given)."""
    return validate({"model": "pointmass", "terrain": terrain, "effects": effects, "start": start,
                     "numerics": numerics or {}})


def alpha_g(slope_deg: float, mu: float) -> float:
    """g (sin θ - μ cos θ)."""
    t = math.radians(slope_deg)
    return G * (math.sin(t) - mu * math.cos(t))


#: members of the timing batch: a single call costs ~0.15 ms of set-up whatever its length, so the
#: kernel is timed on a batch of identical members (serial kernel) and the time per member reported
TIMING_BATCH = 200


def run_timed(scene, terrain=None, repeats: int = 5, batch: int = TIMING_BATCH):
    """Run ``scene`` recorded (for the error) and time its kernel unrecorded; return (run, s per member).

    The time is the best of ``repeats`` calls of the serial kernel on ``batch`` copies of the member,
    divided by ``batch`` (what one member of an ensemble costs; compilation excluded).
    """
    run = run_path(scene, terrain)
    rows = np.repeat(run.start.row()[None, :], batch, axis=0)
    wall = best_of(lambda: run.model.run(rows, record=False, parallel=False), repeats) / batch
    return run, wall


TIMING = f"kernel time per member (best of several calls on {TIMING_BATCH} identical members, serial)"


def _main_point(run):
    rec = run.point_records(0)
    return rec[:, L.R_T], rec[:, L.R_S], rec[:, L.R_V], rec[:, L.R_M]


def _steps(run) -> int:
    return int(run.out[L.O_STEPS])


# -- time step -------------------------------------------------------------------------------------
def rk4_pcm(dts=DT_LADDER, *, repeats: int = 5) -> Ladder:
    """RK4 time-step ladder on the PCM speed V(t) (expected order 4)."""
    mu, c, t_max = 0.2, 1e-3, 40.0
    vt = math.sqrt(alpha_g(30.0, mu) / c)
    ladder = Ladder("pointmass", "rk4_dt_pcm", "RK4 time step, PCM speed on a 30° slope", "time step dt", "s",
                    "max |V - V_t tanh(V_t c t)| over the steps (m/s)",
                    "physics.md §2.4 PCM closed form (V_t = 56.6203 m/s)", (3.5, 4.5), targets=(1e-3, 1e-6, 1e-9), timing=TIMING)
    for dt in dts:
        run, wall = run_timed(pointmass_scene(plane(30.0), closed_form_effects(mu=mu, c=c), START,
                                              {"t_max_s": t_max, "dt_s": dt}), repeats=repeats)
        t, _, v, _ = _main_point(run)
        err = float(np.max(np.abs(v - vt * np.tanh(t * vt * c))))
        ladder.rungs.append(Rung(dt, err, wall, extra={"steps": _steps(run)}))
    return ladder.mark_floor(floor=1e-11)


def rk4_bc_stop(dts=STOP_DT_LADDER, *, repeats: int = 5) -> Ladder:
    """RK4 time-step ladder on the B + C stopping distance on level ground (expected order 4)."""
    mu, b, c, v0 = 0.2, 0.1, 0.005, 30.0
    a = mu * G
    d = math.sqrt(4.0 * c * a - b * b)
    t_stop = 2.0 / d * (math.atan((2.0 * c * v0 + b) / d) - math.atan(b / d))
    s_stop = math.log(1.0 + (b * v0 + c * v0 ** 2) / a) / (2.0 * c) - b / (2.0 * c) * t_stop
    ladder = Ladder("pointmass", "rk4_dt_stop", "RK4 time step, B + C stop on level ground from 30 m/s",
                    "time step dt", "s", "|s - s_stop| (m)",
                    f"physics.md §2.4 closed form (s_stop = {s_stop:.4f} m, t_stop = {t_stop:.5f} s)", (3.5, 4.5),
                    targets=(1e-2, 1e-4, 1e-6), timing=TIMING)
    for dt in dts:
        run, wall = run_timed(pointmass_scene(plane(0.0, length_m=1000.0), closed_form_effects(mu=mu, b=b, c=c),
                                              {**START, "speed_mps": v0, "direction_deg": 0.0}, {"dt_s": dt}),
                              repeats=repeats)
        err = abs(float(run.out[L.O_SH]) - s_stop)
        ladder.rungs.append(Rung(dt, err, wall,
                                 extra={"steps": _steps(run), "t_stop_error_s": float(run.out[L.O_T]) - t_stop,
                                        "end_reason": run.end_reason()}))
    return ladder.mark_floor(floor=1e-9)


def growing_mass_speed(s, mu=0.2, m0=1e5, k=50.0, C=100.0, slope_deg=30.0):
    """V(s) of a mass growing as M0 + k s from rest under μ M g cos θ + C V² (physics.md §2.4)."""
    e = (2.0 * C + 3.0 * k) / k
    s = np.asarray(s, dtype=float)
    return np.sqrt(2.0 * alpha_g(slope_deg, mu) * (m0 + k * s) / (2.0 * C + 3.0 * k)
                   * (1.0 - (m0 / (m0 + k * s)) ** e))


def rk4_growing_mass(dts=DT_LADDER, *, repeats: int = 5) -> Ladder:
    """RK4 time-step ladder on the growing-mass speed V(s) (expected order 4)."""
    mu, m0, k, C = 0.2, 1e5, 50.0, 100.0
    ladder = Ladder("pointmass", "rk4_dt_growing", "RK4 time step, growing mass M0 + k s on a 30° slope",
                    "time step dt", "s", "max |V - V(s)| over the steps (m/s)",
                    "physics.md §2.4 growing-mass closed form (V(300 m) = 36.259036 m/s)", (3.5, 4.5),
                    targets=(1e-3, 1e-6, 1e-9), timing=TIMING)
    for dt in dts:
        run, wall = run_timed(pointmass_scene(plane(30.0), closed_form_effects(mu=mu, C=C, alpha_e=k),
                                              {**START, "mass_kg": m0}, {"t_max_s": 40.0, "dt_s": dt}),
                              repeats=repeats)
        _, s, v, _ = _main_point(run)
        err = float(np.max(np.abs(v - growing_mass_speed(s, mu, m0, k, C))))
        ladder.rungs.append(Rung(dt, err, wall, extra={"steps": _steps(run)}))
    return ladder.mark_floor(floor=1e-11)


def dopri5_pcm(rtols=RTOL_LADDER, *, repeats: int = 5) -> Ladder:
    """Dormand-Prince tolerance ladder on the PCM speed (the error follows the tolerance, order ~1)."""
    mu, c, t_max = 0.2, 1e-3, 40.0
    vt = math.sqrt(alpha_g(30.0, mu) / c)
    ladder = Ladder("pointmass", "dopri5_rtol_pcm", "Dormand-Prince 5(4) tolerance, PCM speed on a 30° slope",
                    "relative tolerance rtol", "-", "max |V - V_t tanh(V_t c t)| over the steps (m/s)",
                    "physics.md §2.4 PCM closed form", (0.6, 1.3), targets=(1e-3, 1e-6), timing=TIMING)
    for rtol in rtols:
        run, wall = run_timed(pointmass_scene(plane(30.0), closed_form_effects(mu=mu, c=c), START,
                                              {"t_max_s": t_max, "dt_s": 10.0, "integrator": "dopri5",
                                               "rtol": rtol}), repeats=repeats)
        t, _, v, _ = _main_point(run)
        err = float(np.max(np.abs(v - vt * np.tanh(t * vt * c))))
        ladder.rungs.append(Rung(rtol, err, wall, extra={"steps": _steps(run)}))
    return ladder.mark_floor(min_ratio=1.0, floor=1e-11)


# -- terrain grid spacing ----------------------------------------------------------------------------
def write_bowl_dem(directory: Path, spacing_m: float) -> Path:
    """The bowl of :data:`BOWL` gridded at ``spacing_m`` and written as a float64 GeoTIFF."""
    params = {k: v for k, v in BOWL.items() if k != "kind"}
    surface = analytic_surface_classes()["bowl"](**params, spacing_m=spacing_m)
    path = Path(directory) / f"bowl_{spacing_m:g}m.tif"
    Terrain.from_analytic(surface).write_geotiff("topographic__elevation", path, dtype="float64")
    return path


def dem_spacing(spacings=SPACING_LADDER, *, dt_s: float = 0.002, repeats: int = 3,
                workdir: str | Path | None = None) -> Ladder:
    """DEM grid-spacing ladder on the bowl against the analytic-terrain run (expected order 2 to 3)."""
    numerics = {"dt_s": dt_s, "t_max_s": 60.0}
    exact, exact_wall = run_timed(pointmass_scene({**BOWL, "spacing_m": 5.0}, DEM_EFFECTS, BOWL_START, numerics),
                                  repeats=repeats)
    rec0 = exact.point_records(0)
    ladder = Ladder("pointmass", "dem_spacing_bowl", "DEM spacing, bicubic bowl (R = 300 m) vs its formula",
                    "DEM grid spacing", "m", "max |V_DEM(t) - V_formula(t)| over the run (m/s)",
                    f"the same run on the analytic bowl (runout {float(exact.out[L.O_SH]):.2f} m, "
                    f"{exact.end_reason()}, kernel {exact_wall * 1e3:.2f} ms)", (2.0, 3.5), targets=(1e-2, 1e-3, 1e-4), timing=TIMING)
    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        for h in spacings:
            path = write_bowl_dem(Path(tmp), h)
            run, wall = run_timed(pointmass_scene({"kind": "dem", "path": str(path)}, DEM_EFFECTS, BOWL_START,
                                                  numerics), repeats=repeats)
            rec = run.point_records(0)
            n = min(len(rec), len(rec0))
            err = float(np.max(np.abs(rec[:n, L.R_V] - rec0[:n, L.R_V])))
            ladder.rungs.append(Rung(h, err, wall, extra={
                "final_position_difference_m": math.hypot(float(run.out[L.O_X] - exact.out[L.O_X]),
                                                          float(run.out[L.O_Y] - exact.out[L.O_Y])),
                "runout_difference_m": float(run.out[L.O_SH] - exact.out[L.O_SH]),
                "end_reason": run.end_reason()}))
    return ladder.mark_floor(floor=1e-9)


def ladders(quick: bool = False) -> list[Ladder]:
    """Every point-mass ladder (``quick``: fewer rungs)."""
    if quick:
        return [rk4_pcm((2.0, 1.0, 0.5)), rk4_bc_stop((1.0, 0.5, 0.25)), rk4_growing_mass((2.0, 1.0, 0.5)),
                dopri5_pcm((1e-4, 1e-6, 1e-8)), dem_spacing((40.0, 20.0, 10.0))]
    return [rk4_pcm(), rk4_bc_stop(), rk4_growing_mass(), dopri5_pcm(), dem_spacing()]
