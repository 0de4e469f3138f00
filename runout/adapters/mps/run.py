"""Running an ``mps`` scene and writing its products.

Products in the output directory: ``frames/*.vtp`` with ``fluid.pvd`` (ParaView series of the fluid;
``walls.vtp`` once), ``timeseries.csv`` (t, dt, front position, kinetic energy, max speed, surface
particles, solver iterations, collisions), PNG snapshots (``snapshot_<k>.png``) and case figures,
checkpoints for ``--resume``; the framework adds ``summary.json`` with the returned figures.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from mps.core.vtk_series import VtkSeries, as_3d
from mps.fluid.figures import snapshot
from runout.adapters.mps.build import build_simulation
from runout.adapters.mps.references import case_figures, case_figures_numbers
from runout.errors import InputError
from runout.io.atomic import atomic_path
from runout.io.checkpoint import Checkpointer
from runout.io.table import CsvSeries
from runout.models import RunOptions
from runout.progress import Progress

COLUMNS = ("t_s", "dt_s", "front_position_m", "kinetic_energy_j", "max_speed_m_per_s", "surface_particles",
           "pressure_iterations", "viscosity_iterations", "collisions")


class _Products:
    """Frames, time series, snapshots and checkpoints of one run."""

    def __init__(self, scene, sim, out_dir: Path, setup=None):
        self.scene, self.sim, self.out_dir, self.setup = scene, sim, out_dir, setup
        num, out = scene.numerics, scene.output
        self.t_end = num.t_end_s
        self.frame_dt = num.frame_interval_s if num.frame_interval_s is not None else self.t_end / 50
        self.series = CsvSeries(out_dir / "timeseries.csv", COLUMNS)
        self.frames = VtkSeries(out_dir, "fluid") if out.frames else None
        self.checkpointer = Checkpointer(out_dir, scene.digest())
        self.snapshot_count = out.snapshots if out.figures else 0
        self.next_frame = 0
        self.next_snapshot = 0
        self.snapshots: list[str] = []

    # state that must survive a resume
    def state(self) -> dict:
        state = {"rows": self.series.rows, "frames": self.frames.entries if self.frames else [],
                 "next_frame": self.next_frame, "next_snapshot": self.next_snapshot,
                 "snapshots": self.snapshots}
        if hasattr(self.setup, "state"):
            state.update(self.setup.state())
        return state

    def restore(self, state: dict) -> None:
        if hasattr(self.setup, "restore"):
            self.setup.restore(state)
        self.series.rows = [list(r) for r in state["rows"]]
        if self.frames is not None:
            self.frames.restore(state["frames"])
        self.next_frame = int(state["next_frame"])
        self.next_snapshot = int(state["next_snapshot"])
        self.snapshots = list(state["snapshots"])

    def record(self, dt: float) -> None:
        sim = self.sim
        s = sim.step_stats
        self.series.append(float(sim.t), float(dt), sim.front_position(), sim.kinetic_energy(), sim.max_speed(),
                           int(s.get("surface_particles", 0)), int(s.get("pressure_iterations", 0)),
                           int(s.get("viscosity_iterations", 0)), int(s.get("collisions", 0)))

    def outputs(self, final: bool = False) -> None:
        sim = self.sim
        eps = 1e-9 * max(self.frame_dt, 1e-30)
        if self.frames is not None and (sim.t >= self.next_frame * self.frame_dt - eps or final):
            if not (final and self.frames.entries and self.frames.entries[-1][0] == sim.t):
                self.write_frame()
            while self.next_frame * self.frame_dt <= sim.t + eps:
                self.next_frame += 1
        if self.snapshot_count:
            times = np.linspace(0.0, self.t_end, self.snapshot_count) if self.snapshot_count > 1 else [self.t_end]
            while self.next_snapshot < len(times) and sim.t >= times[self.next_snapshot] * (1 - 1e-12) - eps:
                self.write_snapshot()
                self.next_snapshot += 1

    def write_frame(self) -> None:
        p, nf = self.sim.particles, self.sim.n_fluid
        self.frames.write(self.sim.t, p.x[:nf], velocity=p.u[:nf], pressure=p.p[:nf],
                          displacement=p.x[:nf] - p.x0[:nf], marker=p.marker[:nf],
                          speed=np.linalg.norm(p.u[:nf], axis=1))

    def write_walls(self) -> None:
        if self.frames is None:
            return
        # lazy for start-up speed: pyvista loads only when this runs
        import pyvista as pv

        p, nf = self.sim.particles, self.sim.n_fluid
        cloud = pv.PolyData(as_3d(p.x[nf:].astype(float)))
        cloud.point_data["kind"] = p.kind[nf:].astype(np.int32)
        cloud.point_data["pressure"] = p.p[nf:]
        with atomic_path(self.out_dir / "walls.vtp") as tmp:
            cloud.save(str(tmp), binary=True)

    def write_snapshot(self) -> None:
        p, nf = self.sim.particles, self.sim.n_fluid
        walls = p.x[nf:][p.kind[nf:] != 2] if len(p) > nf else np.zeros((0, p.dim))
        name = f"snapshot_{self.next_snapshot}.png"
        snapshot(self.out_dir / name, p.x[:nf], np.linalg.norm(p.u[:nf], axis=1), p.p[:nf], walls, self.sim.t,
                 title=self.scene.name)
        if name not in self.snapshots:
            self.snapshots.append(name)

    def checkpoint(self) -> None:
        state = self.sim.state()
        state.update(self.state())
        self.checkpointer.save(self.sim.step_count, state)
        self.series.flush()


def run(scene, options: RunOptions) -> dict:
    """Run an MPS scene; write the products; return the summary figures."""
    start = time.perf_counter()
    sim, setup = build_simulation(scene)
    num = scene.numerics
    out_dir = Path(options.out_dir)
    products = _Products(scene, sim, out_dir, setup)
    resumed_from = None
    latest = products.checkpointer.latest() if options.resume else None
    if options.resume and latest is None:
        raise InputError(f"{out_dir}: no checkpoint to resume from (run with numerics.checkpoint_interval_steps > 0)")
    if latest is not None:
        step, state = latest
        sim.load_state(state)
        products.restore(state)
        resumed_from = step
    else:
        if num.settling_steps:
            sim.settle(num.settling_steps, num.settling_dt_s if num.settling_dt_s is not None else num.dt_max_s / 1000)
        products.write_walls()
        products.outputs()
    interval = num.checkpoint_interval_steps
    stop_after = options.max_steps
    steps_here = 0
    with Progress(num.t_end_s, "mps", enabled=options.progress) as bar:
        while sim.t < num.t_end_s * (1 - 1e-12):
            dt = sim.step(num.t_end_s)
            products.record(dt)
            products.outputs()
            if hasattr(setup, "after_step"):
                setup.after_step(sim)
            if interval and sim.step_count % interval == 0:
                products.checkpoint()
            bar.update(sim.t)
            steps_here += 1
            if stop_after is not None and steps_here >= stop_after:
                products.series.flush()
                return {"interrupted_after_steps": steps_here, "t_s": sim.t}
    products.outputs(final=True)
    products.series.flush()
    summary = summarize(scene, sim, setup, products, time.perf_counter() - start)
    summary["resumed_from_step"] = resumed_from
    if scene.output.figures:
        summary.update(case_figures(scene, sim, setup, products, out_dir))
    return summary


def summarize(scene, sim, setup, products, wall_s: float) -> dict:
    """Summary figures of a finished run."""
    p, nf = sim.particles, sim.n_fluid
    calls = dict(sim.runner.calls)
    seconds = {k: round(v, 6) for k, v in sim.runner.seconds.items()}
    rows = products.series.rows
    summary = {
        "case": scene.case.kind, "dimension": scene.case.dimension,
        "particles": len(p), "fluid_particles": nf, "wall_particles": p.n_wall, "dummy_particles": p.n_dummy,
        "steps": sim.step_count, "t_end_s": sim.t,
        "final_front_position_m": sim.front_position(), "final_kinetic_energy_j": sim.kinetic_energy(),
        "final_max_speed_m_per_s": sim.max_speed(),
        "collisions_total": int(sim.totals.get("collisions", 0)),
        "neighbor_builds": int(sim.totals.get("neighbor_builds", 0)),
        "mean_pressure_iterations": float(np.mean([r[6] for r in rows])) if rows else 0.0,
        "mean_viscosity_iterations": float(np.mean([r[7] for r in rows])) if rows else 0.0,
        "stage_calls": calls, "stage_seconds": seconds,
        "model_wall_time_s": wall_s,
        "frames": len(products.frames.entries) if products.frames else 0,
        "snapshots": products.snapshots,
        "case_info": setup.info,
    }
    summary.update(case_figures_numbers(scene, sim, setup))
    return summary
