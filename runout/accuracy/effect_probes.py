"""Only the effects a scene calls for: scenes with every effect of a model, the same with effects
removed, and per-effect counters of the kernels that ran.

Used by ``tests/effects`` (an absent effect's counter is 0, every present one's is not) and by
``runout bench effects`` (the cost of a step with all effects and with each one switched off).

Counters, per model:

* **pointmass**: one compiled kernel serves every effect set; each slot calls its effect's law when the
  member's switch is on and the no-op otherwise (:mod:`runout.pointmass.protocol`).
  :func:`pointmass_counts` runs the kernel's own Python source (numba's ``NUMBA_DISABLE_JIT``, in a
  subprocess) under a profile hook that counts every call of every effect's laws: the same code and
  the same branches on the switches as the compiled kernel, so an absent effect's count is 0 only if
  its law is never called.
* **mps**: the numba kernels each effect's stages call (pressure: number density, free surface, PPE
  assembly and source, pressure gradient; viscosity: the explicit update or the implicit assembly;
  bingham: strain rate and viscosity field; collision: the collision kernel) are wrapped by counting
  functions while the run lasts (:func:`counting_kernels`); gravity's stage is a numpy update, counted
  by its stage counter; ``wall_slip`` has no kernel of its own (it sets the slip coefficient of the bed
  walls inside the viscous kernels), its counter is the number of steps run with the slip law on.
* **granular**: every call of the compiled contact stage is counted for the effects whose law it binds
  (a kernel with ``rolling = none`` has the no-op rolling law compiled in), gravity by calls of its
  kernel ``integrate.add_gravity``.
"""

from __future__ import annotations

import contextlib
import copy
import importlib
from typing import Callable, Iterator

from mps.granular import integrate, solver
from runout.adapters.granular.simulation import Simulation
from runout.adapters.mps.build import build_simulation
from runout.errors import InputError
from runout.scene.load import validate

MODELS = ("pointmass", "mps", "granular")


def registry(model: str):
    """The effect registry of ``model``."""
    if model == "pointmass":
        from runout.pointmass.effects import EFFECTS
    elif model == "mps":
        # the registry of the model asked for: only that model's modules load
        from runout.adapters.mps.effects import EFFECTS
    elif model == "granular":
        from runout.adapters.granular.effects import EFFECTS
    else:
        raise InputError(f"effects: model {model!r}: allowed: {', '.join(MODELS)}")
    return EFFECTS


def all_effects(model: str) -> tuple[str, ...]:
    """Every effect the model registers, in registry order."""
    return tuple(registry(model).names())


def without(model: str, effect: str, effects: tuple[str, ...] | None = None) -> tuple[str, ...]:
    """``effects`` (default: all) less ``effect`` and every effect that requires it (transitively)."""
    reg = registry(model)
    keep = list(effects if effects is not None else all_effects(model))
    gone = {effect}
    changed = True
    while changed:
        changed = False
        for name in list(keep):
            if name in gone:
                keep.remove(name)
                changed = True
            elif set(reg.spec(name).requires) & gone:
                gone.add(name)
    return tuple(keep)


# -- point mass ------------------------------------------------------------------------------------
PM_PARAMS = {
    "friction": {"mu": 0.25},
    "curvature": {},
    "viscous_drag": {"B_N_s_per_m": 1e4},
    "turbulent_drag": {"C_kg_per_m": 1500.0},
    "entrainment": {"alpha_e_kg_per_m": 200.0, "alpha_d_kg_per_s": 100.0},
    "spreading": {"interval_m": 20.0, "epsilon": 0.3, "max_points": 16},
}
PM_VALLEY = {"kind": "parabolic_valley", "length_m": 500.0, "width_m": 300.0, "slope_deg": 30.0,
             "curvature_per_m": 0.04, "spacing_m": 10.0}


def pointmass_scene(effects: tuple[str, ...], *, t_max_s: float = 10.0, dt_s: float = 0.05):
    """The paper's valley with the given effects (10 s from 5 m/s on the thalweg, off-centre)."""
    from runout.scene.load import validate

    return validate({"model": "pointmass", "terrain": dict(PM_VALLEY),
                     "effects": {name: copy.deepcopy(PM_PARAMS[name]) for name in effects},
                     "start": {"x_m": 20.0, "y_m": 160.0, "mass_kg": 6.4e5, "speed_mps": 5.0},
                     "numerics": {"t_max_s": t_max_s, "dt_s": dt_s}})


#: the slots (law counters) that belong to each effect
PM_COUNTERS = {"friction": ("friction", "static_hold"), "curvature": ("normal_force",),
               "viscous_drag": ("viscous_drag",), "turbulent_drag": ("turbulent_drag",),
               "entrainment": ("entrainment",), "spreading": ("branch_due", "lateral_speed")}


def pointmass_law_calls(scene_data: dict, source: str) -> dict:
    """Calls of every effect law (by slot) in a run of the scene, with the kernel as plain Python.

    Run in a process with ``NUMBA_DISABLE_JIT=1`` (:func:`pointmass_counts` starts it): the njit
    functions are then the Python functions they compile, and ``sys.setprofile`` sees each call.
    Returns ``{"counters": {slot: law calls}, "steps": accepted steps, "out": the result row}``.
    """
    import sys

    from runout.pointmass import layout as L
    from runout.pointmass.effects import EFFECTS
    from runout.pointmass.simulation import run_path
    from runout.scene.load import validate

    scene = validate(scene_data, source=source)
    laws = {}
    for name in EFFECTS.names():
        for slot, fn in EFFECTS.spec(name).factory.SLOTS.items():
            laws[getattr(fn, "__code__", None)] = slot
    counts = {slot: 0 for slot in laws.values()}

    def hook(frame, event, _arg):
        if event == "call":
            slot = laws.get(frame.f_code)
            if slot is not None:
                counts[slot] += 1

    sys.setprofile(hook)
    try:
        run = run_path(scene)
    finally:
        sys.setprofile(None)
    return {"counters": counts, "steps": int(run.out[L.O_STEPS]), "out": [float(v) for v in run.out]}


def pointmass_counts(scene) -> dict:
    """Per-effect law calls of ``scene``'s run (kernel as plain Python, in a subprocess), and its compiled run.

    ``"effects"``: calls of each effect's laws; ``"counters"``: calls per slot; ``"steps"``: accepted
    steps; ``"run"``: the same scene run by the compiled kernel (whose result row must equal the
    Python run's: the traced code is the code that runs).
    """
    import json
    import os
    import subprocess
    import sys

    from runout.pointmass.simulation import run_path

    code = ("import json, sys; from runout.accuracy.effect_probes import pointmass_law_calls as f; "
            "a = json.load(sys.stdin); print(json.dumps(f(a['scene'], a['source'])))")
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    proc = subprocess.run([sys.executable, "-c", code], input=json.dumps({"scene": scene.to_dict(),
                          "source": scene.source}), capture_output=True, text=True, env=env)
    if proc.returncode != 0:
        raise RuntimeError(f"the traced point-mass run failed: {proc.stderr.strip().splitlines()[-1:]}")
    traced = json.loads(proc.stdout.strip().splitlines()[-1])
    raw = traced["counters"]
    run = run_path(scene)
    return {"effects": {e: sum(raw[c] for c in PM_COUNTERS[e]) for e in PM_COUNTERS},
            "counters": raw, "steps": traced["steps"], "traced_out": traced["out"], "run": run}


# -- MPS -------------------------------------------------------------------------------------------
MPS_PARAMS = {
    "gravity": {},
    "pressure": {},
    "viscosity": {},
    "bingham": {"yield_stress_pa": 1000.0, "plastic_viscosity_pa_s": 20.0, "yield_point_r": 0.01},
    "wall_slip": {"beta_pa_s_per_m": 2e5},
    "collision": {},
}
#: the kernels (module, function) each MPS effect's stages call
MPS_KERNELS = {
    "pressure": (("mps.fluid.operators", "number_density"), ("mps.fluid.pressure", "free_surface"),
                 ("mps.fluid.pressure", "baseline_rhs"), ("mps.fluid.pressure", "assemble_ppe"),
                 ("mps.fluid.operators", "pressure_gradient")),
    "viscosity": (("mps.fluid.viscosity", "explicit_viscosity"), ("mps.fluid.viscosity", "assemble_implicit")),
    "bingham": (("mps.fluid.operators", "strain_rate"), ("mps.fluid.rheology", "viscosity_field")),
    "collision": (("mps.fluid.collision", "collide"),),
}


def mps_scene(effects: tuple[str, ...], *, ratio: int = 5, length_ratio: int = 10, t_end_s: float = 6.0):
    """A Bingham film on 30° (h = 20 mm, h/l0 = ``ratio``) with the given effects, steps of up to 2 s.

    Without ``bingham`` but with ``viscosity`` the fluid is Newtonian at μ_0 (2000 Pa s).
    """
    h = 0.02
    l0 = h / ratio
    fluid = {"density_kg_per_m3": 1000.0}
    if "viscosity" in effects and "bingham" not in effects:
        fluid["viscosity_pa_s"] = 2000.0
    return validate({"model": "mps", "case": {"kind": "film", "thickness_m": h, "length_m": length_ratio * l0,
                                              "slope_deg": 30.0},
                     "effects": {name: copy.deepcopy(MPS_PARAMS[name]) for name in effects}, "fluid": fluid,
                     "numerics": {"l0_m": l0, "t_end_s": t_end_s, "dt_max_s": 2.0},
                     "output": {"figures": False, "frames": False, "snapshots": 0}})


@contextlib.contextmanager
def counting_kernels(targets: dict[str, tuple[tuple[str, str], ...]]) -> Iterator[dict[str, int]]:
    """Wrap module-level kernels by counting functions while the block runs.

    ``targets`` maps a counter name to ``(module, attribute)`` pairs; every call of any of them adds one
    to that counter. The originals are put back on exit.
    """
    counts = {name: 0 for name in targets}
    saved = []

    def wrap(name: str, fn: Callable) -> Callable:
        def counted(*args, **kwargs):
            counts[name] += 1
            return fn(*args, **kwargs)
        counted.__wrapped__ = fn
        return counted

    try:
        for name, pairs in targets.items():
            for module_name, attr in pairs:
                module = importlib.import_module(module_name)
                original = getattr(module, attr)
                saved.append((module, attr, original))
                setattr(module, attr, wrap(name, original))
        yield counts
    finally:
        for module, attr, original in reversed(saved):
            setattr(module, attr, original)


def mps_counts(scene, steps: int = 3) -> dict:
    """Per-effect kernel call counts of ``steps`` steps of ``scene`` (see the module docstring).

    A fixed number of steps, not the scene's end time: without viscosity the film is inviscid and the
    Courant limit would take thousands of steps to the same time.
    """
    with counting_kernels(MPS_KERNELS) as counts:
        sim, _ = build_simulation(scene)
        for _ in range(steps):
            sim.step()
    effects = dict(counts)
    effects["gravity"] = sim.runner.calls.get("gravity", 0)
    effects["wall_slip"] = sim.step_count if sim.slip_on else 0
    return {"effects": effects, "stage_calls": dict(sim.runner.calls), "steps": sim.step_count, "sim": sim}


# -- granular --------------------------------------------------------------------------------------
GRANULAR_PARAMS = {
    "contact": {"contact_time_s": 1e-3, "restitution": 0.5},
    "sliding_friction": {"mu": 0.5},
    "rolling_resistance": {"shape_beta": 0.5, "critical_angle_zeta": 1.0},
    "twisting_resistance": {"mu_twist": 0.1},
    "gravity": {},
}
#: the law slot (and its absent value) each contact effect binds into the compiled contact stage
GRANULAR_SLOTS = {"contact": (0, None), "sliding_friction": (1, "none"), "rolling_resistance": (2, "none"),
                  "twisting_resistance": (3, "none")}


def granular_scene(effects: tuple[str, ...], *, width_m: float = 0.004, height_m: float = 0.005,
                   t_end_s: float = 0.002):
    """A collapsing column of 1 mm spheres (3-D, ~90 grains) with the given effects."""
    return validate({"model": "granular", "seed": 12345,
                     "case": {"kind": "repose", "material": "g", "column_width_m": width_m,
                              "column_height_m": height_m},
                     "materials": {"g": {"diameter_m": 1e-3, "density_kg_per_m3": 1000.0, "diameter_spread": 0.1}},
                     "effects": {name: copy.deepcopy(GRANULAR_PARAMS[name]) for name in effects},
                     "numerics": {"dimension": 3, "t_end_s": t_end_s}})


@contextlib.contextmanager
def counting_contact_stage() -> Iterator[dict[str, int]]:
    """Count calls of the compiled contact stage per effect whose law it binds, and of gravity."""
    counts = {name: 0 for name in (*GRANULAR_SLOTS, "gravity")}
    original_kernel, original_gravity = solver.contact_kernel, integrate.add_gravity

    def kernel(*laws):
        compiled = original_kernel(*laws)
        served = [e for e, (slot, absent) in GRANULAR_SLOTS.items() if laws[slot] != absent]

        def counted(*args):
            for e in served:
                counts[e] += 1
            return compiled(*args)
        counted.__name__ = compiled.__name__
        return counted

    def gravity(*args):
        counts["gravity"] += 1
        return original_gravity(*args)

    solver.contact_kernel, integrate.add_gravity = kernel, gravity
    try:
        yield counts
    finally:
        solver.contact_kernel, integrate.add_gravity = original_kernel, original_gravity


def granular_counts(scene) -> dict:
    """Per-effect kernel call counts of a run of ``scene``."""
    with counting_contact_stage() as counts:
        sim = Simulation(scene)
        sim.advance(sim.total_steps)
    return {"effects": dict(counts), "effect_calls": sim.solver.runner.effect_calls(),
            "kernel": sim.solver.kernel_name, "steps": sim.solver.steps, "sim": sim}


def scene_for(model: str, effects: tuple[str, ...], **kw):
    return {"pointmass": pointmass_scene, "mps": mps_scene, "granular": granular_scene}[model](effects, **kw)
