"""The flow model's accuracy ladders and its avaKot benchmark.

``runout bench accuracy flow``: relative L2 errors of the slope-normal thickness h (and of h |U|, in the
rung extras) at t = 5 s against the dam break with Coulomb friction (Faccanoni & Mangeney 2012, front
half) and the similarity solution of Hutter et al. (1993), against the grid spacing, with wall times.

``runout bench flow``: avaKot (AvaFrame, 5 m DEM), samosAT with the set samosATAuto picks, null run.
Where AvaFrame is installed in its own environment (``--avaframe-python PATH`` or
``$RUNOUT_AVAFRAME_PYTHON``), com1DFA and this model run on the case in one run
(:func:`runout.peers.avaframe.side_by_side`) and both wall times and their ratio are printed. Without it:
this model's wall time, active-cell updates per second and the comparison with the stored com1DFA
reference avaKotNullTest (IoU of peak pressure > 1 kPa, runout angle along path_aimec), and the last
measured ratio with its source (:data:`LAST_MEASURED`, benchmarks/flow-avaframe.md).

``runout bench flow ensemble``: :mod:`runout.hazard.flow_bench` (avaKot flow ensemble on 1 and 2 workers).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np

from runout.accuracy.ladder import Ladder, Rung
from runout.flow.analytic import dam_break, similarity_fields
from runout.flow.effects import EFFECTS
from runout.flow.solver import FlowModel, Numerics
from runout.flow.testing import plane, terrain_from_array
from runout.scene.schema import Context

#: the last side-by-side measurement of com1DFA and this model on avaKot, one core each
#: (benchmarks/flow-avaframe.md, section "runout bench flow: com1DFA and the flow in one run")
LAST_MEASURED = {"date": "2026-12-25", "com1dfa_wall_time_s": 36.7, "runout_wall_time_s": 4.8, "ratio": 7.67,
                 "load_average_1min": 0.9, "source": "benchmarks/flow-avaframe.md"}


def _model(terrain, effects, **numerics):
    built = EFFECTS.build(EFFECTS.table_spec().check(effects, "effects", Context(source="bench")))
    return FlowModel(terrain, built, Numerics(**numerics))


def dam_break_rung(dx: float) -> Rung:
    phi = np.radians(22.0)
    ncol = int(round(300 / dx)) + 1
    nodata = np.zeros((5, ncol), bool)
    nodata[0] = nodata[-1] = True
    t = terrain_from_array(plane(5, ncol, dx, 22.0, z0_m=500.0), dx, xmin_m=-160.0, nodata=nodata)
    x, y = t.node_xy()
    xi = x / np.cos(phi)
    h = np.where((xi > -120) & (xi <= 0) & ~t.nodata_mask, 1.0, 0.0)
    m = _model(t, {"coulomb_friction": {"mu": float(np.tan(np.radians(21.0)))}}, t_max_s=5.0,
               stop_kinetic_energy_fraction=0.0)
    start = time.perf_counter()
    r = m.run(h)
    wall = time.perf_counter() - start
    ha, ua, a, b = dam_break(xi, 5.0)
    sel = (y == 2 * dx) & (xi > a) & (xi < b + 20)
    hn, un = r.final_thickness_m[sel], r.final_speed_mps[sel]
    eh = float(np.linalg.norm(hn - ha[sel]) / np.linalg.norm(ha[sel]))
    ehu = float(np.linalg.norm(hn * un - (ha * ua)[sel]) / np.linalg.norm((ha * ua)[sel]))
    return Rung(setting=dx, error=eh, wall_s=wall, extra={"error_hu": ehu, "steps": r.summary["steps"]})


def similarity_rung(dx: float) -> Rung:
    zeta = np.radians(35.0)
    nx, ny = int(round(330 * np.cos(zeta) / dx)) + 1, int(round(280 / dx)) + 1
    t = terrain_from_array(plane(ny, nx, dx, 35.0, z0_m=500.0), dx, xmin_m=-110 * np.cos(zeta), ymin_m=-140.0)
    x, y = t.node_xy()
    xi = x / np.cos(zeta)
    h0, _, _ = similarity_fields(xi, y, 0.0)
    m = _model(t, {"coulomb_friction": {"mu": float(np.tan(np.radians(25.0)))}}, t_max_s=5.0,
               stop_kinetic_energy_fraction=0.0)
    start = time.perf_counter()
    r = m.run(h0)
    wall = time.perf_counter() - start
    ha, ua, va = similarity_fields(xi, y, 5.0)
    qa = ha * np.hypot(ua, va)
    eh = float(np.linalg.norm(r.final_thickness_m - ha) / np.linalg.norm(ha))
    ehu = float(np.linalg.norm(r.final_thickness_m * r.final_speed_mps - qa) / np.linalg.norm(qa))
    centre = float((r.final_thickness_m * xi).sum() / r.final_thickness_m.sum())
    centre_exact = float((ha * xi).sum() / ha.sum())
    return Rung(setting=dx, error=eh, wall_s=wall, extra={"error_hu": ehu, "steps": r.summary["steps"],
                                                          "centre_m": centre, "centre_exact_m": centre_exact})


def ladders(quick: bool = False) -> list[Ladder]:
    """The dam-break and similarity-solution ladders (``quick``: three rungs each)."""
    spacings = (5.0, 2.5, 1.25) if quick else (5.0, 2.5, 1.25, 0.625)
    dam_break_rung(10.0)          # compile the kernels outside the timings
    out = []
    for name, title, make, ref in (
            ("dam_break_dx", "dam break, 22 deg plane, Coulomb 21 deg, front half at t = 5 s", dam_break_rung,
             "Faccanoni & Mangeney (2012) test 2 (examples/avaframe/README.md)"),
            ("similarity_dx", "similarity solution, 35 deg plane, 25 deg friction, at t = 5 s", similarity_rung,
             "Hutter, Siegel, Savage & Nohguchi (1993), runout.flow.analytic")):
        lad = Ladder(model="flow", name=name, title=title, parameter="grid spacing dx", unit="m",
                     norm="relative L2 error of h (h|U| in the extras)", reference=ref,
                     expected_order=(0.5, 2.0), targets=(0.2, 0.1, 0.05))
        lad.rungs = [make(dx) for dx in spacings]
        if name == "similarity_dx":
            lad.notes.append("the error floor near 9 % is the solution's approximation (bed friction along the "
                             "slope, not along the velocity as in the model)")
        out.append(lad.mark_floor())
    return out


def run_benchmark(args) -> dict:
    """``runout bench flow [ensemble]``: see the module docstring."""
    from runout.errors import InputError

    target = getattr(args, "target", None)
    if target == "ensemble":
        return ensemble_benchmark(args)
    if target is not None:
        raise InputError(f"runout bench flow {target}: unknown target; allowed: ensemble (or none: avaKot against "
                         "com1DFA)")
    from runout.peers import avaframe

    reason = avaframe.available(args)
    if reason is None:
        return peer_benchmark(args)
    figures = stored_reference_benchmark(args)
    last = LAST_MEASURED
    print(f"{'com1DFA':>30}: not run here: {reason}")
    print(f"{'last measured ratio':>30}: {last['ratio']:.3g} (com1DFA {last['com1dfa_wall_time_s']:.0f} s / runout "
          f"{last['runout_wall_time_s']:.0f} s, {last['date']}, load {last['load_average_1min']:.1f}; "
          f"{last['source']})")
    figures["com1dfa"] = {"run": False, "reason": reason, "last_measured": dict(last)}
    return figures


def peer_benchmark(args) -> dict:
    """com1DFA and this model on avaKot in one run (:func:`runout.peers.avaframe.side_by_side`)."""
    from runout.peers import avaframe

    rows = avaframe.side_by_side(args)
    for row in rows:
        print(f"{'case':>30}: {row['case']} ({row['setup']}, {row['threads']} core)")
        print(f"{'com1DFA wall time (s)':>30}: {row['peer']:.1f}")
        print(f"{'runout flow wall time (s)':>30}: {row['runout']:.1f} ({row['runout_end_reason']} at "
              f"{row['runout_end_time_s']:.0f} s)")
        print(f"{'ratio com1DFA / runout':>30}: {row['ratio']:.3g}")
        print(f"{'IoU ppr > 1 kPa vs com1DFA':>30}: {row['iou_ppr_above_1kpa']:.3f}")
        print(f"{'load average (1 min)':>30}: {row['load_average']:.1f}")
    return {"side_by_side": rows}


def ensemble_benchmark(args) -> dict:
    """``runout bench flow ensemble``: the avaKot flow ensemble on 1 and 2 workers."""
    from runout.errors import InputError
    from runout.hazard.flow_bench import run_ensemble_benchmark

    quick = getattr(args, "quick", False)
    members = getattr(args, "members", None)
    members = (4 if quick else 200) if members is None else members
    text = getattr(args, "workers", None) or "1,2"
    try:
        workers = tuple(int(w) for w in str(text).split(","))
    except ValueError:
        raise InputError(f"--workers {text}: expected comma-separated integers >= 1, e.g. 1,2") from None
    if members < 1 or min(workers) < 1:
        raise InputError(f"--members {members} / --workers {text}: expected integers >= 1")
    figures = run_ensemble_benchmark(members, workers, t_max_s=60.0 if quick else None)
    print(f"{'case':>30}: {figures['case']}")
    print(f"{'members':>30}: {figures['members']} (t_max {figures['t_max_s']:.0f} s, {figures['cpu_count']} CPUs)")
    for run in figures["runs"]:
        print(f"{str(run['workers']) + ' worker(s)':>30}: {run['wall_time_s']:.1f} s wall, "
              f"{run['members_per_min']:.3g} members/min, load {run['load_average_1min']:.1f}, "
              f"{'identical to' if run['identical_to_first'] else 'DIFFERENT from'} the first run")
    return figures


def stored_reference_benchmark(args) -> dict:
    """This model on avaKot against the stored com1DFA reference avaKotNullTest."""
    import json

    from runout.analysis.aimec import footprint_overlap
    from runout.analysis.reference import resample_to_terrain
    from runout.flow.products import runout_summary
    from runout.flow.scene import build
    from runout.scene.load import load_scene

    scene = load_scene("flow_avakot")
    if getattr(args, "quick", False):
        scene = scene.with_values({"numerics.t_max_s": 30.0})
    terrain, model, depth = build(scene)
    model.run(np.where(np.arange(depth.size) == int(np.argmax(depth)), 1.0, 0.0))   # compile
    start = time.perf_counter()
    result = model.run(depth)
    wall = time.perf_counter() - start
    load = os.getloadavg()[0]
    s = result.summary
    ref_dir = Path("examples/avaframe/avaKot/reference/avaKotNullTest")
    ppr = next(ref_dir.glob("*_ppr.tif"))
    theirs = resample_to_terrain(ppr, terrain)
    iou = footprint_overlap(result.peak_pressure_kpa, np.asarray(theirs).reshape(-1), terrain.cell_size_m ** 2)
    runout, _ = runout_summary(terrain, result, depth, scene.output.runout_line)
    aimec = json.loads((ref_dir / "aimec" / "aimec_summary.json").read_text())
    ref_angle = _find(aimec, "runout_angle") or _find(aimec, "runoutAngle")
    figures = {
        "case": "avaKot, samosAT " + s["effects"]["samosat"]["parameter_set"] + ", null run",
        "end_reason": s["end_reason"], "end_time_s": s["end_time_s"], "wall_time_s": wall,
        "steps": s["steps"], "cell_updates": s["cell_updates"],
        "cell_updates_per_s": s["cell_updates"] / wall, "load_average_1min": load,
        "iou_ppr_above_1kpa": iou.jaccard, "overlap": iou.to_dict(),
        "runout_angle_deg": runout.get("runout_angle_deg"), "reference_runout_angle_deg": ref_angle,
        "delta_runout_angle_deg": (runout.get("runout_angle_deg") - ref_angle) if ref_angle else None,
        "max_pressure_kpa": float(result.peak_pressure_kpa.max()), "max_speed_mps": float(result.peak_speed_mps.max()),
        "mass_balance_relative_error": s["mass_balance_relative_error"],
    }
    for k, v in figures.items():
        print(f"{k:>30}: {v if not isinstance(v, float) else f'{v:.6g}'}")
    return figures


def _find(data, key):
    """First value of ``key`` anywhere in a nested dict (the AIMEC summary's layout varies)."""
    if isinstance(data, dict):
        for k, v in data.items():
            if k == key and isinstance(v, (int, float)):
                return float(v)
            found = _find(v, key)
            if found is not None:
                return found
    return None
