"""Leave-one-out cross-validation of the hazard models on AvaFrame cases (``runout hazard validate``).

For every case (an AvaFrame avalanche directory with a reference result), every model predicts the
case's peak-pressure field *without seeing its reference*, and the prediction is scored against the
reference with ana3AIMEC's definitions along ``path_aimec`` (:mod:`runout.analysis`):

* runout-angle error: ours − the reference's ``runoutAngle`` (degrees; AIMEC start and runout stations
  from the cells above 1 kPa);
* runout-distance error: our s_runout − the reference's ``sRunout`` (m, along the thalweg);
* start error: our s_start − the reference's (sRunout − ΔS_xy): where the mapped area begins;
* footprint IoU: intersection over union of the cells above 1 kPa (the reference's ppr put on our grid,
  nearest neighbour).

Models (:data:`MODELS`; a model is a :class:`ValidationModel`, see there how the flow model plugs in):

* ``pointmass``: the point-mass ensemble with mu *transferred* from the other cases: every null-test
  case's mu is fitted to its own reference once (main path, :func:`runout.hazard.calibrate.calibrate_mu`);
  the left-out case gets the median of the fitted mu of the other null-test cases of its release volume
  class (com1DFA's samosATAuto classes, :mod:`runout.hazard.friction_sets`), or of all of them when none
  shares it (a named res/ent case is predicted, never fitted on);
* ``pointmass-ab``: no fit to any reference: mu calibrated to the α–β runout point of the case's own
  ``pathAB`` profile (AvaFrame com3Hybrid's idea);
* ``alphabeta``: the α–β runout point itself (angle and distance only, no footprint);
* ``flow``: the depth-averaged flow (:mod:`runout.flow`), nothing fitted: AvaFrame's samosAT law with the
  parameter set of the case's release volume class (samosATAuto) and the reference's simulation type
  (``ent``: entrainment from ``Inputs/ENT``, ``res``: forest resistance from ``Inputs/RES``); one nominal
  run (:func:`predict_flow`). Not in the default list (a run costs tens of seconds per case): name it.

A case whose only reference is not a null simulation (avaParabola: forest resistance; avaHelixChannel:
entrainment) takes part only when it is named (``CASE=REFERENCE``), and its rows carry the warning.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from runout.errors import InputError

MU = "effects.friction.mu"


@dataclass
class Case:
    """One validation case: its hazard setup (terrain, release, thalweg), reference and scene."""

    name: str
    directory: Path
    scene: object
    setup: object
    reference: object
    warning: str | None
    volume_class: str
    fit: dict = field(default_factory=dict)


@dataclass(frozen=True)
class ValidationModel:
    """A model in the cross-validation.

    Attributes
    ----------
    name : str
    fit : callable or None
        ``fit(case) -> dict``: parameters fitted to the case's own reference (run on the training cases
        only); None for a model that fits nothing.
    transfer : callable or None
        ``transfer(case, training_cases) -> dict``: the parameters of the left-out case from the training
        cases' fits.
    predict : callable
        ``predict(case, params) -> ndarray``: the peak-pressure field (kPa) at the nodes of
        ``case.setup.terrain``, or a dict ``{"runout": RunoutAlongThalweg-like dict}`` for a model without
        a field. The flow model plugs in as ``ValidationModel("flow", None, None, predict)`` with
        ``predict`` running ``case.scene``'s terrain and release with its own (samosAT) parameters and
        returning ``avalanche__max_pressure`` (:func:`predict_flow`).
    """

    name: str
    fit: Callable | None
    transfer: Callable | None
    predict: Callable


# -- the point mass ---------------------------------------------------------------------------------
def fit_pointmass(case) -> dict:
    """mu of the case's main path fitted to its own reference's runout angle (training cases only)."""
    from runout.hazard.calibrate import calibrate_mu

    res = calibrate_mu(case.setup, case.reference.runout_angle_deg, (0.02, 1.0), scan_points=40)
    return {MU: res["mu"], "residual_deg": res["residual_deg"]}


def transfer_pointmass(case, training) -> dict:
    """Median fitted mu of the training cases of the same volume class, else of all training cases."""
    same = [c.fit["pointmass"][MU] for c in training if c.volume_class == case.volume_class]
    pool = same or [c.fit["pointmass"][MU] for c in training]
    how = f"median of {len(pool)} {'same-class' if same else 'other'} case(s)"
    return {MU: float(np.median(pool)), "how": how}


def ensemble_field(case, mu: float, members: int) -> np.ndarray:
    """The comparison-percentile peak-pressure field of the case's ensemble centred on ``mu``."""
    from runout.hazard.study import hazard_fields, run_ensemble_members

    setup = case.setup
    base = setup.pm
    try:
        setup.set_base({MU: float(mu)})
        ens = run_ensemble_members(setup, case.scene.ensemble, members, case.scene.seed)
        fields = hazard_fields(setup, ens.evaluation.results, (50.0,), case.scene.hazard.comparison_percentile)
    finally:
        setup.pm = base
    return fields[fields["comparison_key"]]


def predict_pointmass(case, params, members: int) -> np.ndarray:
    return ensemble_field(case, params[MU], members)


def fit_free_ab(case) -> dict:
    """mu calibrated to the α–β runout point of the case's own profile (no reference)."""
    from runout.hazard.calibrate import calibrate_mu

    ab = ab_of(case)
    res = calibrate_mu(case.setup, ab["runout_angle_deg"], (0.02, 1.0), scan_points=40)
    return {MU: res["mu"], "how": f"alpha-beta target {ab['runout_angle_deg']:.2f} deg"}


def ab_of(case) -> dict:
    """The α–β runout point of the case on its thalweg (cached)."""
    if "alphabeta" not in case.fit:
        from runout.hazard.calibrate import ab_target

        case.fit["alphabeta"] = ab_target(case.setup, case.scene.calibration)
    return case.fit["alphabeta"]


# -- the depth-averaged flow -----------------------------------------------------------------------
def flow_scene_of(case):
    """The flow hazard scene of the case (its reference's simulation type, samosAT of its volume class)."""
    from runout.hazard.avaframe import flow_avaframe_scene
    from runout.scene.load import validate

    data = flow_avaframe_scene(case.directory, reference=case.reference.name, members=1)
    data.pop("ensemble")
    data["output"]["figures"] = False
    return validate(data, source=f"avaframe:{case.directory}", base_dir=case.directory)


def predict_flow(case, params) -> np.ndarray:
    """Peak pressure (kPa) of the nominal flow: samosAT with the parameter set of the release volume class
    and the reference's simulation type (entrainment, forest resistance), nothing fitted to any reference."""
    from runout.hazard.flow_members import FlowHazardSetup

    setup = FlowHazardSetup(flow_scene_of(case))
    if setup.terrain.shape != case.setup.terrain.shape:
        raise InputError(f"{case.name}: the flow's grid {setup.terrain.shape} differs from the case's "
                         f"{case.setup.terrain.shape}")
    result = setup.model.run(setup.depth)
    sam = setup.effects["samosat"]
    params["how"] = (f"samosAT {sam['parameter_set']} (mu {sam['mu']:g}), "
                     f"{'+'.join(n for n in setup.effects if n not in ('samosat', 'curvature')) or 'null'}, "
                     f"{'curvature, ' if 'curvature' in setup.effects else ''}no fit")
    params[MU] = float(sam["mu"])
    case.fit["flow"] = {k: result.summary.get(k) for k in ("end_reason", "end_time_s", "steps",
                                                          "mass_balance_relative_error")}
    return np.asarray(result.peak_pressure_kpa, dtype=float)


def models(members: int) -> dict:
    """The registered validation models (:class:`ValidationModel`) for ensembles of ``members``."""
    return {
        "pointmass": ValidationModel("pointmass", fit_pointmass, transfer_pointmass,
                                     lambda case, p: predict_pointmass(case, p, members)),
        "pointmass-ab": ValidationModel("pointmass-ab", None, lambda case, training: fit_free_ab(case),
                                        lambda case, p: predict_pointmass(case, p, members)),
        "alphabeta": ValidationModel("alphabeta", None, lambda case, training: {"how": "alpha point"},
                                     lambda case, p: {"runout": ab_of(case)}),
        "flow": ValidationModel("flow", None, lambda case, training: {}, predict_flow),
    }


MODELS = ("pointmass", "pointmass-ab", "alphabeta")


# -- cases and scores -------------------------------------------------------------------------------
def load_case(directory, reference: str | None = None, members: int = 100, overrides: dict | None = None) -> Case | str:
    """The case of an AvaFrame directory, or the reason it is left out (no null-test reference)."""
    from runout.analysis.reference import non_null_warning, read_reference
    from runout.hazard.avaframe import avaframe_scene
    from runout.hazard.evaluate import HazardSetup
    from runout.hazard.friction_sets import volume_class
    from runout.scene.load import validate

    root = Path(directory)
    data = avaframe_scene(root, reference=reference, members=members, calibrate="alphabeta")
    if "reference" not in data:
        return (f"{root.name}: left out: no null-test reference (name one with {root.name}=REFERENCE to "
                "compare with a non-null run)")
    if "thalweg" not in data["hazard"]:
        return f"{root.name}: left out: no Inputs/LINES/path_aimec.shp"
    data["output"]["figures"] = False
    scene = validate(data, source=f"avaframe:{root}", base_dir=root)
    if overrides:
        scene = scene.with_values(overrides)
    ref = read_reference(data["reference"]["directory"])
    if ref.runout_angle_deg is None:
        return f"{root.name}: left out: the reference has no aimec/aimec_summary.json"
    setup = HazardSetup(scene)
    return Case(name=root.name, directory=root, scene=scene, setup=setup, reference=ref,
                warning=non_null_warning(ref), volume_class=volume_class(setup.start.release.volume_m3))


def score(case, prediction, theirs) -> dict:
    """Runout-angle and runout-distance errors and the footprint IoU of a prediction."""
    from runout.analysis.aimec import footprint_iou

    ref = case.reference.aimec
    if isinstance(prediction, dict):
        run = prediction["runout"]
        return {"runout_angle_deg": run["runout_angle_deg"], "s_runout_m": run["s_runout_m"],
                "start_error_m": run["s_start_m"] - (ref["sRunout"] - ref.get("deltaSXY", float("nan"))),
                "angle_error_deg": run["runout_angle_deg"] - ref["runoutAngle"],
                "distance_error_m": run["s_runout_m"] - ref["sRunout"], "iou": float("nan")}
    setup = case.setup
    hit = np.flatnonzero(np.nan_to_num(prediction, nan=-np.inf) > setup.threshold_kpa)
    try:
        run = setup.frame.runout(hit, threshold=setup.threshold_kpa)
        angle, s_run, s_start = run.runout_angle_deg, run.s_runout_m, run.s_start_m
    except ValueError:
        angle = s_run = s_start = float("nan")
    return {"runout_angle_deg": angle, "s_runout_m": s_run,
            "start_error_m": s_start - (ref["sRunout"] - ref.get("deltaSXY", float("nan"))),
            "angle_error_deg": angle - ref["runoutAngle"],
            "distance_error_m": s_run - ref["sRunout"],
            "iou": footprint_iou(prediction, theirs, setup.terrain.cell_size_m ** 2, setup.threshold_kpa)}


def cross_validate(cases: list, model_names=MODELS, members: int = 100, log=print, done=None) -> list[dict]:
    """Rows of the leave-one-out table: one per case and model (see the module docstring); ``done()`` is
    called after each row (a progress bar)."""
    from runout.analysis.reference import resample_to_terrain

    registry = models(members)
    for name in model_names:
        if name not in registry:
            raise InputError(f"validation model {name!r}: allowed: {', '.join(registry)}")
    for name in model_names:
        model = registry[name]
        if model.fit is not None:
            for case in [c for c in cases if c.warning is None]:
                t = time.perf_counter()
                case.fit[name] = model.fit(case)
                log(f"  fit {name} on {case.name}: {case.fit[name]} ({time.perf_counter() - t:.1f} s)")
    rows = []
    for case in cases:
        theirs = resample_to_terrain(case.reference.ppr_path, case.setup.terrain, "nearest")
        # fitted only on null-test references: a named res/ent case is predicted, never learnt from
        training = [c for c in cases if c is not case and c.warning is None]
        for name in model_names:
            model = registry[name]
            t = time.perf_counter()
            if model.fit is not None and not training:
                raise InputError(f"validation model {name!r} is fitted on the other cases: give at least two")
            params = model.transfer(case, training) if model.transfer is not None else {}
            pred = model.predict(case, params)
            sc = score(case, pred, theirs)
            rows.append({"case": case.name, "reference": case.reference.name,
                         "sim_type": case.reference.sim_type or "", "volume_class": case.volume_class,
                         "model": name, "mu": params.get(MU, float("nan")), "mu_from": params.get("how", ""),
                         "reference_angle_deg": float(case.reference.aimec["runoutAngle"]),
                         "reference_s_runout_m": float(case.reference.aimec["sRunout"]), **sc,
                         "warning": case.warning or "", "wall_s": time.perf_counter() - t})
            log(f"  {case.name:>16} {name:>13}: angle {sc['angle_error_deg']:+.2f} deg, "
                f"distance {sc['distance_error_m']:+.0f} m, IoU {sc['iou']:.2f}")
            if done is not None:
                done()
    return rows


COLUMNS = ("case", "reference", "sim_type", "volume_class", "model", "mu", "mu_from", "reference_angle_deg",
           "runout_angle_deg", "angle_error_deg", "reference_s_runout_m", "s_runout_m", "distance_error_m",
           "start_error_m", "iou", "warning", "wall_s")


def _f(v, fmt):
    return "–" if isinstance(v, float) and not math.isfinite(v) else format(v, fmt)


def markdown_table(rows: list[dict]) -> str:
    """The table as Markdown, with the mean absolute errors and mean IoU per model."""
    header = ("| case | reference | model | mu (from) | angle ours / ref (deg) | Δ angle (deg) | "
              "s_runout ours / ref (m) | Δ s (m) | Δ start (m) | IoU > 1 kPa |")
    lines = [header, "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ref = r["reference"] + (" ⚠" if r["warning"] else "")
        mu = f"{_f(r['mu'], '.4f')} ({r['mu_from']})" if math.isfinite(r["mu"]) else r["mu_from"]
        lines.append(f"| {r['case']} | {ref} | {r['model']} | {mu} | {_f(r['runout_angle_deg'], '.2f')} / "
                     f"{r['reference_angle_deg']:.2f} | {_f(r['angle_error_deg'], '+.2f')} | "
                     f"{_f(r['s_runout_m'], '.0f')} / {r['reference_s_runout_m']:.0f} | "
                     f"{_f(r['distance_error_m'], '+.0f')} | {_f(r['start_error_m'], '+.0f')} | "
                     f"{_f(r['iou'], '.2f')} |")
    lines += ["", "| model | cases | mean abs Δ angle (deg) | mean abs Δ s (m) | mean IoU |", "|---|---|---|---|---|"]
    for name in dict.fromkeys(r["model"] for r in rows):
        sel = [r for r in rows if r["model"] == name]
        a = np.array([r["angle_error_deg"] for r in sel], float)
        d = np.array([r["distance_error_m"] for r in sel], float)
        iou = np.array([r["iou"] for r in sel], float)
        mean = lambda v: float(np.nanmean(np.abs(v))) if np.isfinite(v).any() else float("nan")
        lines.append(f"| {name} | {len(sel)} | {_f(mean(a), '.2f')} | {_f(mean(d), '.0f')} | "
                     f"{_f(float(np.nanmean(iou)) if np.isfinite(iou).any() else float('nan'), '.2f')} |")
    warned = sorted({r["reference"] + ": " + r["warning"] for r in rows if r["warning"]})
    if warned:
        lines += [""] + [f"⚠ {w}" for w in warned]
    return "\n".join(lines) + "\n"


def write_tables(rows: list[dict], out_dir) -> tuple[Path, Path]:
    """``validate.csv`` and ``validate.md`` in ``out_dir`` (atomically)."""
    from runout.io.atomic import write_text
    from runout.io.table import write_csv

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv = write_csv(out / "validate.csv", COLUMNS, [[r[c] for c in COLUMNS] for r in rows])
    md = write_text(out / "validate.md", markdown_table(rows))
    return Path(csv), Path(md)
