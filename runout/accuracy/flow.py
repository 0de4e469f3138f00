"""The flow model's accuracy ladders and its avaKot benchmark.

``runout bench accuracy flow``: relative L2 errors of the slope-normal thickness h (and of h |U|, in the
rung extras) at t = 5 s against the dam break with Coulomb friction (Faccanoni & Mangeney 2012, front
half) and the similarity solution of Hutter et al. (1993), against the grid spacing, with wall times.

``runout bench flow``: avaKot (AvaFrame, 5 m DEM), samosAT with the set samosATAuto picks, null run:
wall time, active-cell updates per second, the ratio to com1DFA (examples/avaframe/README.md: 48 s for
this case on the 2-vCPU machine, 12.5 s on the AvaFrame developers' machine), and the comparison with the
com1DFA reference avaKotNullTest: IoU of peak pressure > 1 kPa and the runout angle along path_aimec.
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

#: com1DFA wall time of avaKotNullTest, one core (examples/avaframe/README.md, "Reproducibility check")
COM1DFA_KOT_S = 48.0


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
    """``runout bench flow``: avaKot with samosAT (null run) against the com1DFA reference."""
    import json

    from runout.flow.products import runout_summary
    from runout.flow.scene import build
    from runout.analysis.aimec import footprint_overlap
    from runout.analysis.reference import resample_to_terrain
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
        "com1dfa_wall_time_s": COM1DFA_KOT_S,
        "com1dfa_source": "examples/avaframe/README.md (com1DFA of avaframe 2.1, 2-vCPU VM)",
        "speed_ratio_vs_com1dfa": COM1DFA_KOT_S / wall,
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
