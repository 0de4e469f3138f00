"""Figures of the accuracy ladders: error against the setting and against wall time (log-log PNGs).

matplotlib through :class:`matplotlib.figure.Figure` (Agg canvas, no pyplot state); written atomically.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from runout.accuracy.ladder import Ladder
from runout.io.atomic import atomic_path


def _figure(width: float, height: float, ncols: int = 1):
    # lazy for start-up speed: matplotlib loads only when this runs
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, ncols)
    return fig, np.atleast_1d(axes)


def _save(fig, path: Path) -> Path:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    return Path(path)


def error_time_figure(ladders: Sequence[Ladder], path: str | Path, title: str) -> Path | None:
    """Two log-log panels for the ladders that have errors: error against the resolution parameter
    (markers; the fitted law as a line, its order in the legend; rungs left out of the fit hollow) and
    error against wall time (one line per ladder). Returns the path, or None if no ladder has errors."""
    with_errors = [lad for lad in ladders if any(np.isfinite(r.error) and r.error > 0 for r in lad.rungs)]
    if not with_errors:
        return None
    fig, (ax_h, ax_t) = _figure(11.0, 4.6, 2)
    colours = [f"C{i}" for i in range(10)]
    for k, lad in enumerate(with_errors):
        c = colours[k % len(colours)]
        rungs = [r for r in lad.rungs if np.isfinite(r.error) and r.error > 0]
        h = np.array([r.setting for r in rungs])
        e = np.array([r.error for r in rungs])
        t = np.array([r.wall_s for r in rungs])
        fit = np.array([r.fit for r in rungs])
        p, const = lad.error_law()
        label = f"{lad.name}: order {p:.2f}" if np.isfinite(p) else f"{lad.name}: no order"
        ax_h.loglog(h[fit], e[fit], "o", color=c, label=label)
        ax_h.loglog(h[~fit], e[~fit], "o", color=c, markerfacecolor="none")
        if np.isfinite(p):
            hh = np.geomspace(h[fit].min(), h[fit].max(), 20)
            ax_h.loglog(hh, const * hh ** p, "-", color=c, lw=1)
        ax_t.loglog(t, e, "o-", color=c, label=lad.name)   # in ladder order (coarse to fine)
    ax_h.set_xlabel("resolution parameter h (each ladder's own: dt, spacing, rtol, ...)")
    ax_h.set_ylabel("error (each ladder's norm, see the report)")
    ax_h.set_title("error against resolution (hollow: left out of the fit)")
    ax_h.legend(fontsize=7)
    ax_h.grid(True, which="both", alpha=0.3)
    ax_t.set_xlabel("wall time per run (s)")
    ax_t.set_ylabel("error")
    ax_t.set_title("error against wall time")
    ax_t.legend(fontsize=7)
    ax_t.grid(True, which="both", alpha=0.3)
    fig.suptitle(title)
    return _save(fig, Path(path))


def two_layer_figure(ladder: Ladder, path: str | Path) -> Path | None:
    """Median displacement of the settled layer against the grain diameter, with and without rolling
    resistance (the particle-size ladder of the two-layer slope)."""
    rungs = [r for r in ladder.rungs if "settled_median_with_rolling_d" in r.extra]
    if not rungs:
        return None
    fig, (ax,) = _figure(5.5, 4.2)
    d = np.array([1e3 * r.setting for r in rungs])
    ax.semilogy(d, [r.extra["settled_median_with_rolling_d"] for r in rungs], "o-", label="with rolling resistance, 0.2 s")
    ax.semilogy(d, [r.extra["settled_median_without_rolling_d"] for r in rungs], "s-",
                label="without, 0.1 s")
    ax.semilogy(d, [r.extra["new_median_with_rolling_d"] for r in rungs], "^--", label="new snow (with), 0.2 s")
    ax.axhline(0.5, color="k", lw=0.8, ls=":", label="half a diameter")
    ax.set_xlabel("grain diameter (mm)")
    ax.set_ylabel("median displacement (diameters)")
    ax.set_title("two-layer slope (paper Fig. 9): median displacement")
    ax.invert_xaxis()
    ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.3)
    return _save(fig, Path(path))
