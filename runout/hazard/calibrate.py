r"""Calibrate the Coulomb coefficient (and the turbulent drag) to a runout angle (and max speed).

What is matched: the runout angle along the thalweg of the *main path* (the deterministic run with the
scene's values, widened into its lateral band, the release counting for the start station) — the same
measure as ana3AIMEC's on the reference's peak pressure. Why the main path and not the ensemble
median: it is deterministic and one kernel member per trial value, so a whole scan is one kernel call
of a few milliseconds; the ensemble's distributions are then centred on the calibrated values.

Root finding in mu (:func:`calibrate_mu`). On real terrain the runout angle is not a smooth function of
mu: the runout station moves in whole cells (steps of ~0.05 deg) and a point mass can be trapped in a
hollow of the DEM for some mu (avaGar: mu = 0.30 stops 480 m down, mu = 0.28 and 0.32 run 1600 m).
Bisection alone could lock onto such a jump. So:

1. scan: ``scan_points`` values of mu over ``mu_range`` in one kernel call;
2. every bracket where the angle crosses the target upwards (angle < target at the lower mu, >= at the
   upper) is refined by batched bisection (7 interior values per kernel call, the bracket shrinks 8x);
3. the result is the best trial of the lowest-mu bracket that converges (residual <= max(tolerance,
   0.1 deg)): a crossing at a higher mu is a mass that barely leaves its release, whose angle the release
   cells alone decide; without a converged bracket, the trial with the smallest residual overall. A
   bracket that ends on a jump reports its residual honestly.

A member that never exceeds the threshold in the band (it did not move, or left the thalweg's band)
counts as an angle of +inf (too short a runout).

With ``parameters = ["mu", "drag"]`` (:func:`calibrate_mu_drag`) the drag coefficient of
``[effects.turbulent_drag]`` (xi, C or c, whichever the scene uses) is found by a log-scale bisection on
the main point's max speed against ``target_max_speed_mps``, with mu recalibrated to the angle at every
trial drag (nested root finding).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

MU = "effects.friction.mu"

#: interior values per refinement call
REFINE_POINTS = 7


@dataclass
class Calibration:
    """Result of a calibration (angles in degrees, speeds in m/s).

    Attributes
    ----------
    values : dict
        Calibrated dotted keys (``effects.friction.mu`` and, with drag, the drag key).
    target_runout_angle_deg, runout_angle_deg, residual_deg : float
        Target, achieved angle (main path), achieved - target.
    target_max_speed_mps, max_speed_mps, residual_mps : float or None
        The same for the max speed (drag calibration), else the achieved speed only.
    crossings : int
        Upward crossings of the target found by the first mu scan.
    source : dict
        Where the target came from: ``target`` (runout_angle, alphabeta, volume_class, reference) and its
        details (the α–β point, the volume class, the reference's name).
    evaluations, members : int
        Kernel calls and members run.
    history : list of dict
        Every evaluated trial: mu, drag, runout angle, max speed.
    """

    values: dict
    target_runout_angle_deg: float
    runout_angle_deg: float
    residual_deg: float
    target_max_speed_mps: float | None = None
    max_speed_mps: float | None = None
    residual_mps: float | None = None
    crossings: int = 0
    converged: bool = True
    evaluations: int = 0
    members: int = 0
    history: list = field(default_factory=list)
    source: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        out = asdict(self)
        out.pop("history")
        return out

    @property
    def target(self) -> str | None:
        return self.source.get("target")


def _angles(setup, mus, fixed: dict, history: list) -> tuple[np.ndarray, np.ndarray]:
    ev = setup.evaluate([{**fixed, MU: float(m)} for m in mus])
    a = np.asarray(ev.figures["runout_angle_deg"], dtype=float)
    v = np.asarray(ev.figures["max_speed_mps"], dtype=float)
    drag = next(iter(fixed.values()), None)
    for m, ai, vi in zip(mus, a, v):
        history.append({"mu": float(m), "drag": drag, "runout_angle_deg": float(ai), "max_speed_mps": float(vi)})
    return np.where(np.isfinite(a), a, np.inf), v


def _upward(f: np.ndarray) -> np.ndarray:
    return np.flatnonzero((f[:-1] < 0.0) & (f[1:] >= 0.0))


def calibrate_mu(setup, target_deg: float, mu_range=(0.05, 1.0), *, scan_points: int = 40,
                 tolerance_deg: float = 0.01, fixed: dict | None = None, history: list | None = None,
                 max_rounds: int = 8) -> dict:
    """The mu whose main-path runout angle matches ``target_deg`` (see the module docstring).

    Returns
    -------
    dict
        ``mu``, ``runout_angle_deg``, ``residual_deg``, ``max_speed_mps``, ``crossings``, ``converged``.
    """
    fixed = dict(fixed or {})
    history = [] if history is None else history
    grid = np.linspace(float(mu_range[0]), float(mu_range[1]), int(scan_points))
    a, v = _angles(setup, grid, fixed, history)
    f = a - target_deg
    trials = list(zip(grid, f, v))
    crossings = _upward(f)
    first_good = None
    for k in crossings[:8]:
        lo, hi, flo, fhi = grid[k], grid[k + 1], f[k], f[k + 1]
        bracket = [(lo, flo, v[k]), (hi, fhi, v[k + 1])]
        for _ in range(max_rounds):
            if min(abs(flo), abs(fhi)) <= tolerance_deg or hi - lo < 1e-6:
                break
            pts = np.linspace(lo, hi, REFINE_POINTS + 2)[1:-1]
            ap, vp = _angles(setup, pts, fixed, history)
            fp = ap - target_deg
            bracket += list(zip(pts, fp, vp))
            xs = np.concatenate([[lo], pts, [hi]])
            fs = np.concatenate([[flo], fp, [fhi]])
            j = _upward(fs)[0]
            lo, hi, flo, fhi = xs[j], xs[j + 1], fs[j], fs[j + 1]
        trials += bracket
        best_here = min(bracket, key=lambda c: (round(abs(c[1]), 9), c[0]))
        if first_good is None and abs(best_here[1]) <= max(tolerance_deg, 0.1):
            first_good = best_here
    # the lowest-mu crossing that converged (a higher one is a trapped or barely moving mass whose
    # release alone decides the angle); else the best trial overall
    cand = [(abs(fv), m, fv, vv) for m, fv, vv in trials if np.isfinite(fv)]
    if not cand:
        return {"mu": float("nan"), "runout_angle_deg": float("nan"), "residual_deg": float("nan"),
                "max_speed_mps": float("nan"), "crossings": 0, "converged": False}
    if first_good is not None:
        best = (abs(first_good[1]), first_good[0], first_good[1], first_good[2])
    else:
        best = min(cand, key=lambda c: (round(c[0], 9), c[1]))
    return {"mu": float(best[1]), "runout_angle_deg": float(best[2] + target_deg), "residual_deg": float(best[2]),
            "max_speed_mps": float(best[3]), "crossings": len(crossings),
            "converged": bool(len(crossings) > 0 and abs(best[2]) <= max(tolerance_deg, 0.1))}


def default_drag_range(key: str, mass_kg: float) -> tuple[float, float]:
    """Search bracket of a drag coefficient by its reading."""
    if key.endswith("xi_m_per_s2"):
        return 50.0, 50000.0
    if key.endswith("c_per_unit_mass_per_m"):
        return 1e-5, 0.5
    return 1e-5 * mass_kg, 0.5 * mass_kg


def calibrate_mu_drag(setup, drag_key: str, target_deg: float, target_speed: float, mu_range, drag_range, *,
                      scan_points: int = 40, tolerance_deg: float = 0.01, tolerance_mps: float = 0.05,
                      history: list | None = None, outer_scan: int = 8, max_outer: int = 24) -> dict:
    """mu and the drag coefficient matching the runout angle and the max speed (nested root finding)."""
    history = [] if history is None else history

    def inner(d: float) -> dict:
        res = calibrate_mu(setup, target_deg, mu_range, scan_points=scan_points, tolerance_deg=tolerance_deg,
                           fixed={drag_key: float(d)}, history=history)
        res["drag"] = float(d)
        res["speed_residual"] = res["max_speed_mps"] - target_speed
        return res

    logs = np.linspace(math.log(drag_range[0]), math.log(drag_range[1]), outer_scan)
    tried = [inner(math.exp(x)) for x in logs]
    g = np.array([t["speed_residual"] for t in tried])
    sign = np.sign(np.nan_to_num(g, nan=0.0))
    change = np.flatnonzero(sign[:-1] * sign[1:] < 0)
    if change.size:
        k = int(change[0])
        lo, hi = logs[k], logs[k + 1]
        glo = g[k]
        for _ in range(max_outer):
            mid = 0.5 * (lo + hi)
            t = inner(math.exp(mid))
            tried.append(t)
            if abs(t["speed_residual"]) <= tolerance_mps or hi - lo < 1e-4:
                break
            if np.sign(t["speed_residual"]) == np.sign(glo):
                lo, glo = mid, t["speed_residual"]
            else:
                hi = mid
    ok = [t for t in tried if np.isfinite(t["speed_residual"]) and np.isfinite(t["residual_deg"])]
    if not ok:
        return {**tried[-1], "converged": False, "outer_bracket": False}
    best = min(ok, key=lambda t: (abs(t["speed_residual"]) + 10.0 * abs(t["residual_deg"])))
    return {**best, "outer_bracket": bool(change.size),
            "converged": bool(change.size and best["converged"] and abs(best["speed_residual"]) <= 0.5)}


def ab_target(setup, section) -> dict:
    """The runout angle along the thalweg of the alpha-beta runout point (``calibration.ab_*``).

    The profile line of ``ab_path`` that passes nearest the release centroid; the α point
    (``ab_point``) projected onto the thalweg; the angle with ana3AIMEC's definitions from the top of the
    release on the thalweg (:func:`runout.analysis.alphabeta_case.ab_runout_on_thalweg`).
    """
    from runout.analysis.alphabeta import (
        alpha_beta_on_terrain,
        parameter_set,
        read_lines,
        read_points,
    )
    from runout.analysis.alphabeta_case import ab_runout_on_thalweg
    from runout.errors import InputError

    lines = read_lines(section.ab_path)
    name, xy = min(lines, key=lambda item: _distance_to_line(item[1], setup.start.x_m, setup.start.y_m))
    split = read_points(section.ab_split_point) if section.ab_split_point is not None else None
    ((_, res),) = alpha_beta_on_terrain(setup.terrain, [(name, xy)], parameter_set(section.ab_parameters),
                                        split_points=split)
    on = ab_runout_on_thalweg(res, setup.frame, setup.release_nodes, key=section.ab_point)
    if not np.isfinite(on["runout_angle_deg"]):
        raise InputError(f"{setup.scene.source}: key 'calibration.ab_path': the alpha-beta point "
                         f"{section.ab_point!r} of profile {name!r} is not on the thalweg's band")
    return {"profile": name, "parameter_set": res.parameter_set, "point": section.ab_point,
            "beta_deg": res.beta_deg, "alpha_deg": res.points[section.ab_point]["angle_deg"],
            "s_on_profile_m": res.points[section.ab_point]["s_m"], **on}


def _distance_to_line(xy, x: float, y: float) -> float:
    """Horizontal distance of a point from a polyline (its nearest point, ends included)."""
    a, d = xy[:-1, :2], np.diff(xy[:, :2], axis=0)
    t = np.clip(((x - a[:, 0]) * d[:, 0] + (y - a[:, 1]) * d[:, 1]) / np.maximum((d ** 2).sum(axis=1), 1e-300),
                0.0, 1.0)
    return float(np.min(np.hypot(a[:, 0] + t * d[:, 0] - x, a[:, 1] + t * d[:, 1] - y)))


def run_calibration(setup, section, reference=None) -> Calibration:
    """Calibrate as ``[calibration]`` says (:func:`runout.hazard.tables.calibration_target`).

    ``runout_angle``: the given angle; ``alphabeta``: the α–β runout point's angle (:func:`ab_target`);
    ``volume_class``: no search, mu of the release volume class; ``reference``: the reference's own
    runout angle (and peak speed with drag): a fit to the result it is compared with.
    """
    from runout.errors import InputError
    from runout.hazard.friction_sets import class_mu, volume_class
    from runout.hazard.tables import calibration_target

    kind = calibration_target(section)
    history: list = []
    e0, m0 = setup.evaluations, setup.members_run
    source = {"target": kind}
    if kind == "volume_class":
        volume = float(setup.start.release.volume_m3)
        mu = class_mu(volume, section.volume_class_mu)
        ev = setup.evaluate([{MU: mu}])
        angle = float(ev.figures["runout_angle_deg"][0])
        cal = Calibration(values={MU: mu}, target_runout_angle_deg=float("nan"), runout_angle_deg=angle,
                          residual_deg=float("nan"), max_speed_mps=float(ev.figures["max_speed_mps"][0]),
                          crossings=0, converged=True)
        cal.source = {**source, "release_volume_m3": volume, "volume_class": volume_class(volume)}
        cal.evaluations, cal.members = setup.evaluations - e0, setup.members_run - m0
        return cal
    if kind == "runout_angle":
        target = section.target_runout_angle_deg
    elif kind == "alphabeta":
        ab = ab_target(setup, section)
        target = ab["runout_angle_deg"]
        source["alphabeta"] = ab
    else:
        target = reference.runout_angle_deg if reference is not None else None
        if target is None:
            raise InputError(f"{setup.scene.source}: key 'calibration.target': 'reference', but the reference "
                             "has no aimec/aimec_summary.json runoutAngle")
        source["reference"] = reference.name
    if "drag" not in section.parameters:
        res = calibrate_mu(setup, target, section.mu_range, scan_points=section.scan_points,
                           tolerance_deg=section.tolerance_deg, history=history)
        values = {MU: res["mu"]}
        cal = Calibration(values=values, target_runout_angle_deg=float(target),
                          runout_angle_deg=res["runout_angle_deg"], residual_deg=res["residual_deg"],
                          max_speed_mps=res["max_speed_mps"], crossings=res["crossings"],
                          converged=res["converged"])
    else:
        key = setup.drag_key()
        speed = section.target_max_speed_mps
        if speed is None:
            speed = reference.max_speed_mps(setup.density) if reference is not None and kind == "reference" \
                else None
            if speed is None:
                raise InputError(f"{setup.scene.source}: key 'calibration.target_max_speed_mps': missing")
        drag_range = section.drag_range or default_drag_range(key, setup.start.mass_kg)
        res = calibrate_mu_drag(setup, key, target, speed, section.mu_range, drag_range,
                                scan_points=section.scan_points, tolerance_deg=section.tolerance_deg,
                                history=history)
        values = {MU: res["mu"], key: res["drag"]}
        cal = Calibration(values=values, target_runout_angle_deg=float(target),
                          runout_angle_deg=res["runout_angle_deg"], residual_deg=res["residual_deg"],
                          target_max_speed_mps=float(speed), max_speed_mps=res["max_speed_mps"],
                          residual_mps=res["speed_residual"], crossings=res["crossings"],
                          converged=res["converged"])
    cal.source = source
    cal.evaluations = setup.evaluations - e0
    cal.members = setup.members_run - m0
    cal.history = history
    return cal


def fitted_to_reference(calibration) -> bool:
    """Whether a calibration took its target from the reference result."""
    return calibration is not None and calibration.source.get("target") == "reference"


#: the first line of every report whose calibration saw the reference
FITTED_NOTE = ("CALIBRATED TO THE REFERENCE (calibration.target = 'reference'): the agreement below is "
               "fitted, not predicted")
