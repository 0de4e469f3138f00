"""Finished glide runs on disk, so that an interrupted study resumes where it stopped.

Each run of a study is saved as ``runs/<scene digest>-<measure>.npz`` (arrays plus the scalars as JSON)
as soon as it finishes, atomically. ``runout glide --resume DIR`` loads the runs whose scene (the digest
covers every scene value: μ_p, β_s, l0, density, ...) and column reading match and runs only the
others, so the resumed study's tables equal the uninterrupted one's exactly (the saved floats are the
computed ones).
"""

from __future__ import annotations

import json
from dataclasses import fields
from pathlib import Path

import numpy as np

from runout.glide.factors import GlideFactors
from runout.glide.record import GlideRun
from runout.io.atomic import atomic_path

ARRAYS = ("history", "x0", "x", "marker", "walls")


def run_path(directory: Path, scene, measure: str) -> Path:
    return Path(directory) / f"{scene.digest()}-{measure}.npz"


def save_run(path: Path, run) -> Path:
    """Write ``run`` (a :class:`runout.glide.record.GlideRun`) to ``path`` atomically."""
    scalars = {f.name: getattr(run, f.name) for f in fields(run) if f.name not in ARRAYS + ("sim", "factors")}
    f = run.factors
    scalars["factors"] = None if f is None else {"tan_beta": f.tan_beta, "N": f.N, "K": f.K}
    with atomic_path(path, suffix=".npz") as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, scalars=np.array(json.dumps(scalars)), **{k: getattr(run, k) for k in ARRAYS})
    return Path(path)


def load_run(path: Path):
    """The :class:`runout.glide.record.GlideRun` saved at ``path`` (None if absent or unreadable)."""
    path = Path(path)
    if not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            scalars = json.loads(str(data["scalars"]))
            arrays = {k: data[k] for k in ARRAYS}
    except (OSError, ValueError, KeyError):
        return None
    f = scalars.pop("factors")
    factors = None if f is None else GlideFactors(f["tan_beta"], f["N"], f["K"])
    return GlideRun(factors=factors, sim=None, **scalars, **arrays)
