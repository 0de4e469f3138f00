"""Profile figure of the α–β model: the profile, its parabola, the β point, the α_j lines and runout points.

Object-oriented matplotlib (``Figure`` + Agg canvas, no pyplot state).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from runout.io.atomic import atomic_path


def plot_profile(profile, result, path: Path, *, reference_s_m: float | None = None, dpi: int = 130) -> Path:
    """Write the profile figure of one α–β result to ``path`` (PNG) and return it.

    ``reference_s_m``: a runout station to mark on the profile (e.g. a reference result's runout point
    projected onto the path).
    """
    s, z = profile.s, profile.z
    fig = Figure(figsize=(9.0, 5.0))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(s, z, color="k", lw=1.5, label="profile")
    a, b, c = np.polyfit(s, z, 2)
    ax.plot(s, (a * s + b) * s + c, color="0.6", lw=0.8, ls=":", label="quadratic fit")
    ax.plot([0.0, result.s_beta_m], [z[0], result.z_beta_m], color="tab:green", lw=1.0,
            label=f"beta = {result.beta_deg:.2f} deg")
    ax.plot([result.s_beta_m], [result.z_beta_m], "o", color="tab:green")
    colours = {"alpha": "tab:red", "alpha-1sd": "tab:orange", "alpha-2sd": "gold", "alpha+1sd": "tab:purple"}
    for key, pt in result.points.items():
        end = pt["s_m"] if np.isfinite(pt["s_m"]) else s[-1]
        ax.plot([0.0, end], [z[0], z[0] - end * math.tan(math.radians(pt["angle_deg"]))], lw=0.9,
                color=colours.get(key, "tab:blue"), ls="-" if key == "alpha" else "--",
                label=f"{key} = {pt['angle_deg']:.2f} deg" + ("" if np.isfinite(pt["s_m"]) else " (beyond the path)"))
        if np.isfinite(pt["s_m"]):
            ax.plot([pt["s_m"]], [pt["z_m"]], "s", color=colours.get(key, "tab:blue"), ms=5)
    if result.s_split_m > 0:
        ax.axvline(result.s_split_m, color="0.4", lw=0.7, ls="-.", label="split point")
    if reference_s_m is not None and np.isfinite(reference_s_m):
        ax.axvline(reference_s_m, color="tab:blue", lw=1.0, label="reference runout")
    ax.set_xlabel("horizontal distance s along the path (m)")
    ax.set_ylabel("elevation z (m)")
    ax.set_title(f"alpha-beta ({result.parameter_set}): {profile.name}")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    return path
