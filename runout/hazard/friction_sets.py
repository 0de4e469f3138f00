"""Transferable friction: mu of the point mass chosen from the release volume class, not fitted per case.

AvaFrame's com1DFA (``frictModel = samosATAuto``) picks its samosAT parameter set from the release volume:
small below ``volClassSmall`` = 25 000 m³, medium below ``volClassMedium`` = 60 000 m³, large above
(com1DFACfg.ini; the shipped references are S: avaKot, M: avaAlr, L: avaGar, avaParabola,
avaHelixChannel). The hazard study does the same for the point mass's effective Coulomb coefficient:
``calibration.target = "volume_class"`` sets mu from ``calibration.volume_class_mu`` (small, medium, large).

:data:`DEFAULT_CLASS_MU` are the point-mass mu values fitted (main path, Voellmy ξ = 1500 m/s², h = the
release thickness, one point per release region, release speeds, ana3AIMEC start) to the null-test
reference of one case per class: avaKot (S), avaAlr (M), avaGar (L); benchmarks/hazard-validate.md. On
those three cases the set is therefore in-sample; ``runout hazard validate`` measures its skill on cases it
was not fitted on (leave one out).
"""

from __future__ import annotations

#: com1DFA samosATAuto volume class bounds (m³)
VOL_CLASS_SMALL_M3 = 25_000.0
VOL_CLASS_MEDIUM_M3 = 60_000.0
#: point-mass mu of the small, medium and large classes (see the module docstring)
DEFAULT_CLASS_MU = (0.2192, 0.1833, 0.1547)
CLASSES = ("small", "medium", "large")


def volume_class(volume_m3: float) -> str:
    """``small``, ``medium`` or ``large`` for a release volume (m³), as com1DFA's samosATAuto."""
    if volume_m3 < VOL_CLASS_SMALL_M3:
        return "small"
    if volume_m3 < VOL_CLASS_MEDIUM_M3:
        return "medium"
    return "large"


def class_mu(volume_m3: float, table=DEFAULT_CLASS_MU) -> float:
    """mu of the volume class of ``volume_m3`` from ``table`` (small, medium, large)."""
    return float(table[CLASSES.index(volume_class(volume_m3))])
