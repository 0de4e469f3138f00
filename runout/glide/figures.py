"""PNG figures of the glide study (matplotlib ``Figure``, Agg; no pyplot state).

- :func:`block_figure`: the block at t = 0 and at the end, coloured by displacement (the paper's
  Fig. 15), drawn tilted by the slope as in the paper; 3-D runs show the centre slice.
- :func:`tracer_figure`: the sawdust column before and after, with U_a, U_g and V_a marked.
- :func:`factors_figure`: N and K against μ_p, with the sensitivity variants and the paper's row.
- :func:`regression_figure`: μ_p from the fitted formula and from the paper's formula against the
  simulated μ_p.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from runout.io.atomic import atomic_path


def _save(fig, path: Path) -> Path:
    with atomic_path(path) as tmp:
        fig.savefig(tmp)
    return Path(path)


def _tilt(x: np.ndarray, slope_deg: float) -> np.ndarray:
    """Slope frame (along, normal) -> a vertical plane (horizontal, up), mm."""
    th = math.radians(slope_deg)
    along, normal = x[:, 0], x[:, -1]
    return 1e3 * np.column_stack([along * math.cos(th) + normal * math.sin(th),
                                  -along * math.sin(th) + normal * math.cos(th)])


def _centre_slice(run, x: np.ndarray) -> np.ndarray:
    """Rows of the 2-D run, or of a 3-D run the particles in the slice through the tracer column."""
    if x.shape[1] == 2:
        return np.ones(len(x), dtype=bool)
    y_c = run.x0[run.marker == 1, 1].mean()
    return np.abs(run.x0[:, 1] - y_c) < 0.5 * run.l0


def block_figure(path: Path, run, title: str = "") -> Path:
    """The block at t = 0 and at t_end coloured by |displacement| (mm), tilted by the slope."""
    # lazy for start-up speed: matplotlib loads only when this runs
    from matplotlib.figure import Figure

    sel = _centre_slice(run, run.x0)
    disp = 1e3 * np.linalg.norm(run.x - run.x0, axis=1)[sel]
    walls = run.walls
    if walls.shape[1] == 3 and len(walls):
        y_c = run.x0[run.marker == 1, 1].mean()
        walls = walls[np.abs(walls[:, 1] - y_c) < 0.5 * run.l0]
    vmax = max(float(disp.max()), 1e-12)
    fig = Figure(figsize=(12, 4.0), dpi=110, layout="constrained")
    axes = fig.subplots(1, 2, sharex=True, sharey=True)
    size = max(2.0, min(40.0, 2.4e4 / max(sel.sum(), 1)))
    for ax, pos, values, label in ((axes[0], run.x0, np.zeros_like(disp), "t = 0"),
                                   (axes[1], run.x, disp, f"t = {run.t_end:g} s")):
        if len(walls):
            w = _tilt(walls, run.slope_deg)
            ax.scatter(w[:, 0], w[:, 1], s=size, c="0.7", marker="s", linewidths=0)
        p = _tilt(pos[sel], run.slope_deg)
        sc = ax.scatter(p[:, 0], p[:, 1], s=size, c=values, cmap="viridis", vmin=0.0, vmax=vmax, linewidths=0)
        tr = run.marker[sel] == 1
        ax.scatter(p[tr, 0], p[tr, 1], s=size, facecolors="none", edgecolors="red", linewidths=0.8,
                   label="sawdust column")
        ax.set_aspect("equal")
        ax.set_title(f"mu_p = {run.mu_p:g} Pa s, {label}")
        ax.set_xlabel("horizontal (mm)")
    axes[0].set_ylabel("vertical (mm)")
    axes[0].legend(loc="lower left", fontsize=8)
    fig.colorbar(sc, ax=list(axes), label="displacement (mm)", shrink=0.8)
    fig.suptitle(title or f"glide box, {run.dimension}-D, slope {run.slope_deg:g} deg, l0 = {1e3 * run.l0:g} mm")
    return _save(fig, path)


def tracer_figure(path: Path, run, title: str = "") -> Path:
    """The sawdust column (slope frame, mm) at t = 0 and t_end; U_a, U_g and V_a marked."""
    # lazy for start-up speed: matplotlib loads only when this runs
    from matplotlib.figure import Figure

    m = run.marker == 1
    x0, x = 1e3 * run.x0[m], 1e3 * run.x[m]
    order = np.argsort(x0[:, -1])
    x0, x = x0[order], x[order]
    fig = Figure(figsize=(8.5, 5.0), dpi=110)
    ax = fig.subplots()
    fig.subplots_adjust(left=0.09, right=0.72)
    ax.plot(x0[:, 0], x0[:, -1], "o-", color="0.4", label="before (t = 0)")
    ax.plot(x[:, 0], x[:, -1], "o-", color="tab:red", label=f"after (t = {run.t_end:g} s)")
    ax.annotate("", xy=(x[-1, 0], x[-1, -1]), xytext=(x0[-1, 0], x0[-1, -1]),
                arrowprops={"arrowstyle": "->", "color": "tab:blue"})
    ax.annotate("", xy=(x[0, 0], x[0, -1]), xytext=(x0[0, 0], x0[0, -1]),
                arrowprops={"arrowstyle": "->", "color": "tab:green"})
    text = (f"U_a = {1e3 * run.U_a:.3f} mm\nU_g = {1e3 * run.U_g:.3f} mm\nV_a = {1e3 * run.V_a:.3f} mm")
    if run.factors is not None:
        text += f"\ntan beta = {run.factors.tan_beta:.4f}\nN = {run.factors.N:.4f}\nK = {run.factors.K:.4f}"
    fig.text(0.74, 0.88, text, va="top", fontsize=9, family="monospace")
    ax.set_xlabel("along the slope (mm)")
    ax.set_ylabel("normal to the bed (mm)")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title(title or f"sawdust column, mu_p = {run.mu_p:g} Pa s")
    ax.grid(alpha=0.3)
    return _save(fig, path)


def factors_figure(path: Path, study, variants=(), paper_row: dict | None = None) -> Path:
    """N and K against μ_p: the study, its sensitivity variants and the paper's μ_p = 250 row."""
    # lazy for start-up speed: matplotlib loads only when this runs
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4.4), dpi=110)
    axes = fig.subplots(1, 2)
    for s, style in [(study, "o-")] + [(v, "s--") for v in variants]:
        rows = [r for r in s.runs if r.factors is not None]
        mu = [r.mu_p for r in rows]
        axes[0].plot(mu, [r.factors.N for r in rows], style, label=s.label, ms=4)
        axes[1].plot(mu, [r.factors.K for r in rows], style, label=s.label, ms=4)
    if paper_row is not None:
        for ax, key in ((axes[0], "N"), (axes[1], "K")):
            ax.plot([paper_row["mu_p_pa_s"]], [paper_row[key]], "k*", ms=11, label="paper, mu_p = 250")
    for ax, name in ((axes[0], "glide factor N"), (axes[1], "creep factor K")):
        ax.set_xlabel("plastic viscosity mu_p (Pa s)")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=8)
    fig.suptitle("N and K against mu_p")
    fig.tight_layout()
    return _save(fig, path)


def regression_figure(path: Path, study, paper_formula) -> Path:
    """μ_p predicted by the fitted and the paper's formula against the simulated μ_p."""
    # lazy for start-up speed: matplotlib loads only when this runs
    from matplotlib.figure import Figure

    rows = [r for r in study.runs if r.factors is not None]
    mu = np.array([r.mu_p for r in rows])
    N = np.array([r.factors.N for r in rows])
    K = np.array([r.factors.K for r in rows])
    fig = Figure(figsize=(6.0, 5.0), dpi=110)
    ax = fig.subplots()
    lim = [0.0, 1.15 * mu.max()]
    ax.plot(lim, lim, "k-", lw=0.8, label="1 : 1")
    if study.regression is not None:
        ax.plot(mu, study.regression.predict(N, K), "o", label="fitted formula (this study)")
    ax.plot(mu, paper_formula(N, K), "x", color="tab:red", label="paper's formula on these N, K")
    ax.set_xlabel("simulated mu_p (Pa s)")
    ax.set_ylabel("mu_p from the formula (Pa s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("mu_p = c1 N + c2 K + c0")
    return _save(fig, path)
