"""Running a granular scene and writing its products.

Per run: VTK frames with ``particles.pvd`` (position, velocity, spin, diameter, layer, displacement),
``timeseries.csv`` (energies, moving fraction, front position), PNG renders coloured by layer
(particles and the reconstructed surface, at the start and the end) and ``energies.png``; the summary
figures are returned to the framework. Checkpoints are written every ``checkpoint_interval_steps``
steps and hold the whole state (contact histories and neighbour lists included), so a resumed run
writes exactly what the uninterrupted run writes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mps.core.vtk_series import VtkSeries
from mps.granular import render
from mps.granular.measure import case_figures
from mps.granular.solver import ENERGY_NAMES
from runout.adapters.granular.simulation import Simulation
from runout.io.checkpoint import Checkpointer
from runout.io.table import CsvSeries
from runout.progress import Progress

COLUMNS = ("time_s",) + ENERGY_NAMES + ("energy_total_J", "energy_change_J", "moving_fraction",
                                         "front_position_m", "max_speed_m_per_s", "neighbour_builds")


def run_case(scene, options) -> dict:
    """Run ``scene`` into ``options.out_dir``; ``rolling_check`` runs it twice."""
    if scene.case.kind != "rolling_check":
        return run_variant(scene, Path(options.out_dir), options)
    out = Path(options.out_dir)
    runs = {}
    for label, drop in (("with_rolling", ()), ("without_rolling", ("rolling_resistance",))):
        runs[label] = run_variant(scene, out / label, options, drop_effects=drop, keep_state=True)
        if runs[label].get("interrupted_at_step") is not None:
            return {"interrupted": label, **{k: v for k, v in runs[label].items() if k != "_state"}}
    lower = scene.case.lower_material
    summary = {
        "fraction_settled_moved_over_half_diameter_with_rolling":
            runs["with_rolling"]["layers"][lower]["fraction_moved_over_half_diameter"],
        "fraction_settled_moved_over_half_diameter_without_rolling":
            runs["without_rolling"]["layers"][lower]["fraction_moved_over_half_diameter"],
        "median_settled_displacement_diameters_with_rolling":
            runs["with_rolling"]["layers"][lower]["median_displacement_diameters"],
        "median_settled_displacement_diameters_without_rolling":
            runs["without_rolling"]["layers"][lower]["median_displacement_diameters"],
        "time_s": runs["with_rolling"]["time_s"],
    }
    if scene.output.figures:
        states = {k: r.pop("_state") for k, r in runs.items()}
        _comparison(scene, out, states)
    else:
        for r in runs.values():
            r.pop("_state", None)
    summary["runs"] = runs
    return summary


def _comparison(scene, out: Path, states: dict) -> None:
    sim_state = states["with_rolling"]
    names, walls, to_world, dimension = sim_state["names"], sim_state["walls"], sim_state["to_world"], sim_state["dim"]
    labels = {"with_rolling": "with rolling resistance", "without_rolling": "without rolling resistance"}
    panels = [(f"{labels[label]}, t = {s['time']:.2f} s", s["x"], s["radius"], s["material"])
              for label, s in states.items()]
    title = "rolling_check: settled (yellow) and new (red) snow"
    if dimension == 2:
        render.comparison_2d(out / "rolling_check.png", panels, names, walls, to_world, title)
    else:
        for label, s in states.items():
            render.particles_3d(out / f"rolling_check_{label}.png", s["x"], s["radius"], s["material"], names, walls,
                                to_world, f"{label}, t = {s['time']:.2f} s")


def _intervals(sim: Simulation, numerics) -> tuple[int, int, int]:
    frame = max(1, int(round(numerics.frame_interval_s / sim.dt)))
    series = max(1, int(round(numerics.series_interval_s / sim.dt)))
    return frame, series, int(numerics.checkpoint_interval_steps)


def _row(sim: Simulation, e0: float, moving_speed: float) -> list:
    energy = sim.solver.energies()
    total = energy["energy_total_J"]
    return ([sim.solver.time] + [energy[k] for k in ENERGY_NAMES] +
            [total, total - e0, sim.moving_fraction(moving_speed), sim.front_position(), sim.solver.max_speed(),
             sim.solver.neighbour_builds()])


def run_variant(scene, out_dir: Path, options, *, drop_effects=(), keep_state: bool = False) -> dict:
    """One run of ``scene`` (optionally without some effects) into ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    sim = Simulation(scene, drop_effects=drop_effects)
    numerics, output = scene.numerics, scene.output
    frame_steps, series_steps, ckpt_steps = _intervals(sim, numerics)
    tag = scene.digest() + ("" if not drop_effects else "-without-" + "-".join(drop_effects))
    checkpointer = Checkpointer(out_dir, tag)
    series = CsvSeries(out_dir / "timeseries.csv", COLUMNS)
    frames = None
    if output.frames:

        frames = VtkSeries(out_dir, "particles")
    e0 = None
    peak = {"ke": 0.0, "speed_ratio": 0.0}
    latest = checkpointer.latest() if options.resume else None
    if latest is not None:
        _, state = latest
        sim.restore(state)
        series.rows = [list(map(float, r[:-1])) + [int(r[-1])] for r in np.asarray(state["series_rows"])]
        if frames is not None:
            frames.restore(state.get("frame_entries", []))
        e0 = state.get("e0")
        peak = dict(state.get("peak", peak))
    r_min = float(sim.solver.p.radius.min())
    # a partial run stops after max_steps steps of this invocation (the step count is absolute)
    stop_after = None if options.max_steps is None else sim.steps + options.max_steps
    total = sim.total_steps
    with Progress(total, f"granular {scene.case.kind}", enabled=options.progress) as bar:
        bar.update(sim.steps)
        while True:
            step = sim.steps
            main = step - sim.settle_steps
            if main >= 0:
                if e0 is None:
                    e0 = sim.solver.energies()["energy_total_J"]
                if main % series_steps == 0 or step == total:
                    if not series.rows or series.rows[-1][0] < sim.solver.time - 0.5 * series_steps * sim.dt:
                        row = _row(sim, e0, output.moving_speed_m_per_s)
                        series.append(*row)
                        peak["ke"] = max(peak["ke"], row[1] + row[2])
                        peak["speed_ratio"] = max(peak["speed_ratio"], row[COLUMNS.index("max_speed_m_per_s")]
                                                  * sim.dt / r_min)
                        series.flush()
                if frames is not None and (main % frame_steps == 0 or step == total):
                    if not frames.entries or frames.entries[-1][0] < sim.solver.time - 0.5 * frame_steps * sim.dt:
                        _frame(frames, sim)
            if ckpt_steps and step > 0 and step % ckpt_steps == 0 and step != total:
                _checkpoint(checkpointer, sim, series, frames, e0, peak)
            if step >= total:
                break
            if stop_after is not None and step >= stop_after:
                return {"interrupted_at_step": step}
            targets = [total]
            if main < 0:
                targets.append(sim.settle_steps)
            else:
                targets.append(step + series_steps - main % series_steps)
                if frames is not None:
                    targets.append(step + frame_steps - main % frame_steps)
            if ckpt_steps:
                targets.append((step // ckpt_steps + 1) * ckpt_steps)
            if stop_after is not None:
                targets.append(max(stop_after, step + 1))
            sim.advance(min(t for t in targets if t > step) - step)
            bar.update(sim.steps)
    summary = _summary(sim, series, peak, e0)
    if output.figures:
        _renders(scene, sim, out_dir, series)
    if keep_state:
        p = sim.solver.p
        summary["_state"] = {"x": p.x.copy(), "radius": p.radius, "material": p.material, "time": sim.solver.time, "names": sim.table.names, "walls": _permanent_walls(sim),
                             "to_world": sim.setup.to_world, "dim": sim.dimension}
    return summary


def _permanent_walls(sim: Simulation):
    walls = list(sim.setup.walls)
    return walls[:len(walls) - sim.setup.mould_walls]


def _frame(frames, sim: Simulation) -> None:
    p = sim.solver.p
    d = sim.dimension
    frames.write(sim.solver.time, p.x[:, :d], velocity=p.v[:, :d], angular_velocity=p.w, diameter=2 * p.radius,
                 layer=p.material.astype(np.int32), displacement=sim.displacement())


def _checkpoint(checkpointer, sim, series, frames, e0, peak) -> None:
    state = sim.state()
    state["series_rows"] = np.asarray(series.rows, dtype=float).reshape(len(series.rows), len(COLUMNS))
    state["frame_entries"] = [list(e) for e in frames.entries] if frames is not None else []
    state["e0"] = e0
    state["peak"] = peak
    checkpointer.save(sim.steps, state)


def _summary(sim: Simulation, series, peak, e0) -> dict:
    s = sim.solver
    energy = s.energies()
    data = np.asarray(series.rows, dtype=float)
    change = data[:, COLUMNS.index("energy_change_J")] if len(data) else np.zeros(1)
    potential = data[:, COLUMNS.index("potential_J")] if len(data) else np.zeros(1)
    scale = max(peak["ke"], float(potential[0] - potential.min()) if len(potential) else 0.0, 1e-300)
    out = {
        "case": sim.scene.case.kind,
        "dimension": sim.dimension,
        "particles": int(s.p.n),
        "materials": list(sim.table.names[:-1]),
        "effects_run": list(sim.effect_names),
        "contact_kernel": s.kernel_name,
        "time_s": s.time,
        "steps_settling": sim.settle_steps,
        "steps_main": sim.main_steps,
        "neighbour_builds": s.neighbour_builds(),
        "stage_calls": dict(s.runner.calls),
        "effect_calls": s.runner.effect_calls(),
        "max_speed_step_over_radius": peak["speed_ratio"],
        "energies_J": energy,
        "energy_balance_max_error_J": float(np.max(np.abs(change))),
        "energy_balance_relative_error": float(np.max(np.abs(change)) / scale),
        "moving_fraction": sim.moving_fraction(sim.scene.output.moving_speed_m_per_s),
        "front_position_m": sim.front_position(),
        "layers": sim.layer_figures(),
        "pair_constants": sim.table.as_dict(),
    }
    if sim.time_step is not None:
        out.update({k: float(v) if isinstance(v, (int, float)) else v for k, v in sim.time_step.summary().items()})
    else:
        out["dt_s"] = sim.dt
    out.update(sim.setup.info)
    out.update(case_figures(sim))
    return out


def _renders(scene, sim: Simulation, out_dir: Path, series) -> None:
    p = sim.solver.p
    names = sim.table.names
    walls = _permanent_walls(sim)
    to_world = sim.setup.to_world
    t = sim.solver.time
    label = f"{scene.case.kind}, t = {t:.3g} s"
    if series.rows:
        render.energies(out_dir / "energies.png", list(COLUMNS), series.rows, f"{scene.case.kind}: energy budget")
    if sim.dimension == 2:
        render.particles_2d(out_dir / "particles.png", p.x, p.radius, p.material, names, walls, to_world, label)
        if scene.output.surface_render and p.n > 10:
            render.surface_2d(out_dir / "surface.png", p.x, p.radius, p.material, names, walls, to_world,
                              label + " (reconstructed surface)")
    else:
        render.particles_3d(out_dir / "particles.png", p.x, p.radius, p.material, names, walls, to_world, label)
        if scene.output.surface_render and p.n > 10:
            render.surface_3d(out_dir / "surface.png", p.x, p.radius, p.material, names, walls, to_world,
                              label + " (reconstructed surface)")

