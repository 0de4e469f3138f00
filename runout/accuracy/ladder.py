r"""Resolution ladders: a model run at several settings against a reference, with error and wall time.

A :class:`Ladder` is one study: one model, one resolution parameter ``h`` (a time step, a grid or particle
spacing, a tolerance), one error norm against one reference, and one :class:`Rung` per setting with the
error and the wall time it cost. From the rungs it fits the observed convergence order

.. math::

    \varepsilon(h) = C h^{p}, \qquad p = \frac{d \ln \varepsilon}{d \ln h}

by least squares in log-log over the rungs marked for the fit (rungs on the round-off or model-error
floor are kept in the table and left out of the fit), and the cost law :math:`t(h) = D h^{-q}` the same
way; together they give the setting and the predicted wall time for a target error,
:math:`h^* = (\varepsilon^*/C)^{1/p}` (:meth:`Ladder.recommend`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np


@dataclass
class Rung:
    """One setting of a ladder.

    Attributes
    ----------
    setting : float
        The resolution parameter ``h`` (units in :attr:`Ladder.unit`).
    error : float
        The error in the ladder's norm (:attr:`Ladder.norm`); ``nan`` for a rung without a reference.
    wall_s : float
        Wall time of the run (s; compilation excluded).
    fit : bool
        Whether the rung enters the order fit.
    extra : dict
        Further figures of the run (named, printed in the report).
    """

    setting: float
    error: float
    wall_s: float
    fit: bool = True
    extra: dict = field(default_factory=dict)


@dataclass
class Recommendation:
    """The setting a target error asks for.

    Attributes
    ----------
    target : float
        Target error (same norm as the ladder).
    setting : float or None
        ``h*`` from the fitted error law (``None`` when the target is below the ladder's floor).
    predicted_wall_s : float or None
        Wall time the fitted cost law predicts at ``h*``.
    measured : float or None
        Coarsest measured rung whose error meets the target (``None`` if none does).
    note : str
        How it was obtained (fitted, extrapolated beyond the rungs, not reachable).
    """

    target: float
    setting: float | None
    predicted_wall_s: float | None
    measured: float | None
    note: str


@dataclass
class Ladder:
    """A convergence study of one model against one reference.

    Attributes
    ----------
    model : str
        ``pointmass``, ``mps`` or ``granular``.
    name : str
        Short identifier (``rk4_dt_pcm``...).
    title : str
        One line for tables and legends.
    parameter : str
        What ``h`` is (e.g. ``"time step dt"``).
    unit : str
        Unit of ``h`` (``"s"``, ``"m"``, ``"-"``).
    norm : str
        The error norm, named (e.g. ``"max |V - V_exact| over the run (m/s)"``).
    reference : str
        What the error is measured against.
    expected_order : tuple of float
        Interval the fitted order is expected in (``(nan, nan)`` when none is known).
    rungs : list of Rung
    notes : list of str
        Findings worth a sentence in the report.
    targets : tuple of float
        Target errors to print recommendations for.
    timing : str
        What the wall time of a rung covers.
    """

    model: str
    name: str
    title: str
    parameter: str
    unit: str
    norm: str
    reference: str
    expected_order: tuple[float, float] = (math.nan, math.nan)
    rungs: list[Rung] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    targets: tuple[float, ...] = ()
    timing: str = "wall time of one run, compilation excluded"

    def mark_floor(self, min_ratio: float = 1.25, floor: float = 0.0) -> "Ladder":
        """Leave the rungs on a floor out of the fit.

        Walking from the first rung (the coarsest) on, the first rung whose error is not at least
        ``min_ratio`` times smaller than the previous one's, or not above ``floor`` (round-off), and
        every rung after it are marked ``fit = False``: the ladder has stopped converging there (round-off,
        a model error, a second error source). Returns the ladder.
        """
        stalled = False
        prev = None
        for r in self.rungs:
            if not stalled and (not np.isfinite(r.error) or r.error <= floor
                                or (prev is not None and r.error * min_ratio > prev)):
                stalled = True
            if stalled:
                r.fit = False
            prev = r.error
        return self

    # -- fits ------------------------------------------------------------------------------------------
    def _fit_rungs(self) -> list[Rung]:
        return [r for r in self.rungs if r.fit and np.isfinite(r.error) and r.error > 0.0 and r.setting > 0.0]

    def order(self) -> float:
        """Observed order ``p`` of ``error ~ C h^p`` (least squares in log-log; nan with < 2 rungs)."""
        return fit_power_law([r.setting for r in self._fit_rungs()], [r.error for r in self._fit_rungs()])[0]

    def error_law(self) -> tuple[float, float]:
        """``(p, C)`` of ``error = C h^p`` over the fitted rungs."""
        rungs = self._fit_rungs()
        return fit_power_law([r.setting for r in rungs], [r.error for r in rungs])

    def cost_law(self) -> tuple[float, float]:
        """``(-q, D)`` of ``wall = D h^-q`` over all rungs with a positive wall time."""
        rungs = [r for r in self.rungs if r.wall_s > 0.0 and r.setting > 0.0]
        return fit_power_law([r.setting for r in rungs], [r.wall_s for r in rungs])

    def pairwise_orders(self) -> list[float]:
        """Order between consecutive rungs (in the order given): ``ln(e_i/e_j) / ln(h_i/h_j)``."""
        out = []
        for a, b in zip(self.rungs[:-1], self.rungs[1:]):
            if a.error > 0 and b.error > 0 and a.setting != b.setting and np.isfinite(a.error * b.error):
                out.append(math.log(a.error / b.error) / math.log(a.setting / b.setting))
            else:
                out.append(math.nan)
        return out

    def order_within_expected(self) -> bool | None:
        """Whether the fitted order lies in :attr:`expected_order` (``None`` when nothing is expected)."""
        lo, hi = self.expected_order
        p = self.order()
        if not (np.isfinite(lo) and np.isfinite(hi)) or not np.isfinite(p):
            return None
        return lo <= p <= hi

    def recommend(self, target: float) -> Recommendation:
        """The setting and predicted wall time for ``target`` error (see the module docstring)."""
        measured = [r for r in self.rungs if np.isfinite(r.error) and r.error <= target]
        coarsest = max((r.setting for r in measured), default=None)
        p, c = self.error_law()
        if not (np.isfinite(p) and p > 0.0):
            return Recommendation(target, None, None, coarsest, "no convergence law fitted")
        fitted = self._fit_rungs()
        floor = [r for r in self.rungs if not r.fit and np.isfinite(r.error)]
        if floor and target < min(r.error for r in floor):
            return Recommendation(target, None, None, coarsest,
                                  f"below the floor {min(r.error for r in floor):.3g} the ladder reaches")
        h = (target / c) ** (1.0 / p)
        qneg, d = self.cost_law()
        wall = d * h ** qneg if np.isfinite(qneg) else None
        lo, hi = min(r.setting for r in fitted), max(r.setting for r in fitted)
        note = "interpolated" if lo <= h <= hi else "extrapolated from the fitted law"
        return Recommendation(target, h, wall, coarsest, note)

    def recommendations(self) -> list[Recommendation]:
        return [self.recommend(t) for t in self.targets]

    # -- export --------------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        p, c = self.error_law()
        qneg, d = self.cost_law()
        return {
            "model": self.model, "name": self.name, "title": self.title, "parameter": self.parameter,
            "unit": self.unit, "norm": self.norm, "reference": self.reference, "timing": self.timing,
            "expected_order": list(self.expected_order), "order": p, "error_constant": c,
            "cost_exponent": qneg, "cost_constant": d, "order_within_expected": self.order_within_expected(),
            "pairwise_orders": self.pairwise_orders(), "notes": list(self.notes),
            "rungs": [{"setting": r.setting, "error": r.error, "wall_s": r.wall_s, "fit": r.fit, **r.extra}
                      for r in self.rungs],
            "recommendations": [vars(r) for r in self.recommendations()],
        }


def fit_power_law(h: Sequence[float], e: Sequence[float]) -> tuple[float, float]:
    """Least-squares ``(p, C)`` of ``e = C h^p`` in log-log; ``(nan, nan)`` with fewer than 2 distinct h.

    Examples
    --------
    >>> p, c = fit_power_law([0.1, 0.2, 0.4], [3e-4, 2.4e-3, 1.92e-2])
    >>> round(p, 6), round(c, 6)
    (3.0, 0.3)
    """
    h = np.asarray(h, dtype=float)
    e = np.asarray(e, dtype=float)
    ok = (h > 0) & (e > 0) & np.isfinite(h) & np.isfinite(e)
    h, e = h[ok], e[ok]
    if h.size < 2 or np.unique(h).size < 2:
        return math.nan, math.nan
    p, lnc = np.polyfit(np.log(h), np.log(e), 1)
    return float(p), float(math.exp(lnc))


def best_of(func, repeats: int = 3) -> float:
    """Smallest wall time of ``repeats`` calls of ``func()`` (s): robust on a shared machine."""
    best = math.inf
    for _ in range(max(1, repeats)):
        start = time.perf_counter()
        func()
        best = min(best, time.perf_counter() - start)
    return best
