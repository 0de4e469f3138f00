"""Text output of the accuracy ladders: the printed tables and the markdown report ``accuracy.md``."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from runout.accuracy.ladder import Ladder
from runout.io.atomic import write_text


def _g(value, digits: int = 3) -> str:
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(value):
            return "–"
        return f"{value:.{digits}g}"
    return str(value)


def _wall(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:.3g} µs"
    if seconds < 1.0:
        return f"{seconds * 1e3:.3g} ms"
    return f"{seconds:.3g} s"


def _extra_keys(ladder: Ladder) -> list[str]:
    keys: list[str] = []
    for r in ladder.rungs:
        for k in r.extra:
            if k not in keys:
                keys.append(k)
    return keys


def rung_table(ladder: Ladder) -> tuple[list[str], list[list[str]]]:
    """Header and rows of a ladder's table (setting, error, wall time, in the fit, extras)."""
    header = [f"{ladder.parameter} ({ladder.unit})", "error", "wall time", "in fit", *_extra_keys(ladder)]
    rows = []
    for r in ladder.rungs:
        rows.append([_g(r.setting, 4), _g(r.error), _wall(r.wall_s), _g(r.fit),
                     *[_g(r.extra.get(k), 4) for k in _extra_keys(ladder)]])
    return header, rows


def order_line(ladder: Ladder) -> str:
    """One line: the fitted order against the expected interval."""
    p = ladder.order()
    lo, hi = ladder.expected_order
    expected = f", expected {lo:g}–{hi:g}" if math.isfinite(lo) and math.isfinite(hi) else ""
    verdict = {True: " (within)", False: " (OUTSIDE)", None: ""}[ladder.order_within_expected()]
    pairs = ", ".join(_g(x, 3) for x in ladder.pairwise_orders())
    fitted = f"{p:.2f}" if math.isfinite(p) else "none (no convergence law)"
    return f"fitted order {fitted}{expected}{verdict}; between consecutive rungs: {pairs or '–'}"


def recommendation_lines(ladder: Ladder) -> list[str]:
    out = []
    unit = "" if ladder.unit in ("-", "") else f" {ladder.unit}"
    for rec in ladder.recommendations():
        if rec.setting is None:
            out.append(f"target {rec.target:g}: {rec.note}"
                       + (f"; coarsest measured rung that meets it: {rec.measured:g}{unit}"
                          if rec.measured is not None else ""))
            continue
        wall = f", about {_wall(rec.predicted_wall_s)} per run" if rec.predicted_wall_s else ""
        measured = f" (measured: {rec.measured:g} meets it)" if rec.measured is not None else ""
        out.append(f"target {rec.target:g}: {ladder.parameter} = {rec.setting:.3g}{unit}{wall}, "
                   f"{rec.note}{measured}")
    return out


def print_ladder(ladder: Ladder, stream=None) -> None:
    """Print a ladder as a plain-text table with its order and recommendations."""
    out = stream or sys.stdout
    header, rows = rung_table(ladder)
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h) for i, h in enumerate(header)]
    print(f"\n[{ladder.model}] {ladder.title}", file=out)
    print(f"  reference: {ladder.reference}", file=out)
    print(f"  error: {ladder.norm}; time: {ladder.timing}", file=out)
    print("  " + "  ".join(h.rjust(w) for h, w in zip(header, widths)), file=out)
    for row in rows:
        print("  " + "  ".join(c.rjust(w) for c, w in zip(row, widths)), file=out)
    print("  " + order_line(ladder), file=out)
    for line in recommendation_lines(ladder):
        print("  recommended: " + line, file=out)
    for note in ladder.notes:
        print("  note: " + note, file=out)


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def report_markdown(ladders: Sequence[Ladder], figures: dict[str, list[str]], *, machine: str = "") -> str:
    """The markdown report: per model, every ladder's table, order, recommendations, notes and figures."""
    parts = ["# Accuracy against time", "",
             "Written by `runout bench accuracy`. Each ladder runs one model at several resolutions against a "
             "reference; per rung the error (its norm is named) and the wall time (compilation excluded); the "
             "fitted order of error ~ C h^p (rungs on a floor are left out of the fit and marked), and the "
             "setting the fitted law gives for a few target errors with the wall time the cost law predicts.",
             ""]
    if machine:
        parts += [f"Machine: {machine}", ""]
    for model in dict.fromkeys(lad.model for lad in ladders):
        parts += [f"## {model}", ""]
        for name in figures.get(model, []):
            parts += [f"![{model}]({name})", ""]
        for lad in (x for x in ladders if x.model == model):
            header, rows = rung_table(lad)
            parts += [f"### {lad.title}", "", f"Reference: {lad.reference}. Error: {lad.norm}. "
                      f"Wall time: {lad.timing}.", "",
                      markdown_table(header, rows), "", order_line(lad) + ".", ""]
            recs = recommendation_lines(lad)
            if recs:
                parts += ["Recommended settings:", ""] + [f"- {r}" for r in recs] + [""]
            parts += [f"Note: {n}." for n in lad.notes]
            if lad.notes:
                parts.append("")
    return "\n".join(parts).rstrip() + "\n"


def write_report(path: str | Path, ladders: Sequence[Ladder], figures: dict[str, list[str]], **kw) -> Path:
    """Write :func:`report_markdown` to ``path`` atomically."""
    return write_text(path, report_markdown(ladders, figures, **kw))
