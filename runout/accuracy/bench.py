"""``runout bench accuracy [MODEL]``: every model at a ladder of resolutions against its references.

Prints per rung the setting, the error (norm named) and the wall time, then the fitted convergence order
and the recommended setting for a few target errors; writes ``accuracy.md`` (tables and figures),
``accuracy_<model>.png`` (error against the setting and against wall time, log-log, one line per
ladder), ``two_layer.png`` (granular particle-size study) and ``accuracy.json`` into ``--out``
(default ``./runout-output/accuracy/``). ``MODEL``: ``pointmass``, ``mps`` or ``granular`` (default: all);
``--quick``: fewer rungs.
"""

from __future__ import annotations

import importlib
import os
import platform
from pathlib import Path

from runout.accuracy.figures import error_time_figure, two_layer_figure
from runout.accuracy.report import print_ladder, write_report
from runout.errors import InputError
from runout.run import write_json

#: model -> module with ``ladders(quick)``
MODULES = {"pointmass": "runout.accuracy.pointmass", "mps": "runout.accuracy.mps",
           "granular": "runout.accuracy.granular", "flow": "runout.accuracy.flow"}
DEFAULT_OUT = Path("runout-output") / "accuracy"


def models_of(target: str | None) -> list[str]:
    """The models a target names (None: all); an unknown one is a one-line InputError."""
    if target is None:
        return list(MODULES)
    if target not in MODULES:
        raise InputError(f"runout bench accuracy: model {target!r}: allowed: {', '.join(MODULES)} (or none: all)")
    return [target]


def machine_line() -> str:
    return f"{platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}"


def write_products(ladders, out_dir: Path) -> dict:
    """Figures, ``accuracy.md`` and ``accuracy.json`` of ``ladders`` in ``out_dir``; returns the names."""
    out_dir.mkdir(parents=True, exist_ok=True)
    figures: dict[str, list[str]] = {}
    for model in dict.fromkeys(lad.model for lad in ladders):
        mine = [lad for lad in ladders if lad.model == model]
        path = error_time_figure(mine, out_dir / f"accuracy_{model}.png", f"{model}: accuracy against time")
        figures[model] = [path.name] if path else []
        for lad in mine:
            if lad.name == "two_layer_size":
                extra = two_layer_figure(lad, out_dir / "two_layer.png")
                if extra:
                    figures[model].append(extra.name)
    write_report(out_dir / "accuracy.md", ladders, figures, machine=machine_line())
    data = {"ladders": [lad.to_dict() for lad in ladders], "figures": figures, "machine": machine_line()}
    write_json(out_dir / "accuracy.json", data)
    return data


def run_benchmark(args) -> dict:
    """Run the ladders of ``args.target`` (or all), print them, write the report; return the figures."""
    models = models_of(getattr(args, "target", None))
    quick = bool(getattr(args, "quick", False))
    out_dir = Path(args.out) if getattr(args, "out", None) is not None else DEFAULT_OUT
    ladders = []
    for model in models:
        print(f"== {model}: accuracy ladders{' (quick)' if quick else ''}", flush=True)
        for ladder in importlib.import_module(MODULES[model]).ladders(quick=quick):
            print_ladder(ladder)
            ladders.append(ladder)
    data = write_products(ladders, out_dir)
    print(f"\nreport: {out_dir / 'accuracy.md'}")
    return data
