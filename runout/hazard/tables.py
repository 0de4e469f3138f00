"""Names shared by the hazard scene schema and the study: the hazard tables and the calibration targets.

A module of its own so that the study (:mod:`runout.hazard.evaluate`, :mod:`runout.hazard.calibrate`) and
the schema (:mod:`runout.hazard.scene`, which runs the study) need not import each other.
"""

from __future__ import annotations

#: tables of a hazard scene that are not part of its point-mass base
HAZARD_TABLES = ("hazard", "ensemble", "reference", "calibration")
#: calibration targets
TARGETS = ("runout_angle", "alphabeta", "volume_class", "reference")
#: alpha-beta runout points
AB_POINTS = ("alpha", "alpha-1sd", "alpha-2sd", "alpha+1sd")


def calibration_target(cal) -> str | None:
    """The calibration target of a validated ``[calibration]`` (``target`` or what its keys imply)."""
    if cal.target is not None:
        return cal.target
    return "runout_angle" if cal.target_runout_angle_deg is not None else None
