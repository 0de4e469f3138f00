"""Run a validated scene with its model and write the common products.

Every run writes, next to the model's own products, ``summary.json`` (the model's figures plus the
scene echoed back, its hash, the active effects, version and wall time) and ``scene.toml`` (the scene
with every default filled in), so that a result always travels with the configuration that made it.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from runout.io.atomic import write_text
from runout.models import RunOptions, model_output_dir
from runout.scene.load import Scene
from runout.version import __version__


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def write_json(path: str | Path, data: dict) -> Path:
    """Write ``data`` as indented JSON atomically (numpy scalars and arrays converted)."""
    return write_text(path, json.dumps(_jsonable(data), indent=2, allow_nan=False) + "\n")


def run_scene(scene: Scene, *, out_dir: str | Path | None = None, resume: bool = False,
              progress: bool = True) -> tuple[dict, Path]:
    """Run ``scene``; return its summary and the output directory.

    Parameters
    ----------
    scene : Scene
        Validated scene.
    out_dir : path, optional
        Overrides the scene's ``output.directory``.
    resume : bool
        Continue from the checkpoints in the output directory.
    progress : bool
        Allow a progress bar (shown only on a terminal).
    """
    directory = model_output_dir(out_dir, scene.values["output"]["directory"])
    directory.mkdir(parents=True, exist_ok=True)
    options = RunOptions(out_dir=directory, resume=resume, progress=progress)
    start = time.perf_counter()
    summary = dict(scene.spec.run(scene, options))
    summary.update({
        "model": scene.model,
        "active_effects": list(scene.active_effects),
        "scene_source": scene.source,
        "scene_hash": scene.digest(),
        "runout_version": __version__,
        "wall_time_s": time.perf_counter() - start,
        "scene": scene.to_dict(),
    })
    write_json(directory / "summary.json", summary)
    write_text(directory / "scene.toml", scene.to_toml())
    return summary, directory


def print_summary(summary: dict, out_dir: Path) -> None:
    """Print the scalar figures of a summary, one per line."""
    for key, value in summary.items():
        if key in ("scene", "scene_source") or isinstance(value, (dict, list)) and len(str(value)) > 80:
            continue
        if isinstance(value, float):
            value = f"{value:.6g}"
        print(f"{key:>24}: {value}")
    print(f"{'products':>24}: {out_dir}/")
