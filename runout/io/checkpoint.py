"""Checkpoints for long runs: save the full state atomically, resume bit-for-bit.

A checkpoint is an ``.npz`` file in ``<out_dir>/checkpoints/`` holding named arrays and scalars plus the
hash of the scene that produced it. Resuming with a different scene is an error, not a silent mix.
A checkpoint cut short (a disk full, a killed copy) is moved aside as ``*.damaged`` and the run resumes
from the newest intact one, saying so on standard error. Models decide *when* to checkpoint; to make a resumed run equal the uninterrupted one, they must save
everything the next step reads (including random-generator state and solver warm starts) and save at
step counts, never at wall-clock times.
"""

from __future__ import annotations

import json
import re
import sys
import zipfile
from pathlib import Path

import numpy as np

from runout.errors import InputError
from runout.io.atomic import atomic_path

_NAME = re.compile(r"^ckpt_(\d{9})\.npz$")


class Checkpointer:
    """Writes and finds checkpoints of one run.

    Parameters
    ----------
    out_dir : path
        Run output directory; checkpoints go to ``out_dir/checkpoints``.
    scene_hash : str
        :meth:`runout.scene.load.Scene.digest` of the scene.
    keep : int
        Number of newest checkpoints kept on disk.
    """

    def __init__(self, out_dir: str | Path, scene_hash: str, keep: int = 2):
        self.directory = Path(out_dir) / "checkpoints"
        self.scene_hash = scene_hash
        self.keep = max(1, int(keep))

    def save(self, step: int, state: dict) -> Path:
        """Write the state at ``step`` (arrays and JSON-able scalars) and prune old checkpoints."""
        arrays = {f"a_{k}": np.asarray(v) for k, v in state.items() if isinstance(v, np.ndarray)}
        meta = {k: v for k, v in state.items() if not isinstance(v, np.ndarray)}
        header = json.dumps({"scene_hash": self.scene_hash, "step": int(step), "meta": meta})
        path = self.directory / f"ckpt_{int(step):09d}.npz"
        with atomic_path(path) as tmp:
            with open(tmp, "wb") as fh:
                np.savez(fh, __header__=np.frombuffer(header.encode(), dtype=np.uint8), **arrays)
        for old in self.paths()[:-self.keep]:
            old.unlink(missing_ok=True)
        return path

    def paths(self) -> list[Path]:
        if not self.directory.is_dir():
            return []
        return sorted(p for p in self.directory.iterdir() if _NAME.match(p.name))

    def latest(self) -> tuple[int, dict] | None:
        """``(step, state)`` of the newest intact checkpoint, or ``None`` if there is none.

        A newer checkpoint that cannot be read is renamed to ``<name>.damaged`` (so that pruning and
        later saves ignore it) and one line on standard error says which checkpoint the run resumes from.

        Raises
        ------
        InputError
            If the checkpoint was written by a different scene, or if every checkpoint is damaged.
        """
        paths = self.paths()
        if not paths:
            return None
        damaged: list[Path] = []
        for path in reversed(paths):
            try:
                header, state = _read(path)
            except _DAMAGE as exc:
                damaged.append(path)
                reason = f"{type(exc).__name__}: {exc}"
                continue
            if header.get("scene_hash") != self.scene_hash:
                raise InputError(f"{path}: checkpoint was written by scene {header.get('scene_hash')}, "
                                 f"not by this scene ({self.scene_hash}); resume with the same scene")
            for bad in damaged:
                bad.rename(bad.with_name(bad.name + ".damaged"))
            if damaged:
                print(f"runout: checkpoint {damaged[0].name} is damaged ({reason}); moved aside, resuming from "
                      f"{path.name} (step {header['step']})", file=sys.stderr)
            state.update(header["meta"])
            return header["step"], state
        raise InputError(f"{self.directory}: every checkpoint is damaged (newest: {damaged[0].name}, {reason}); "
                         "run again without --resume")


#: what reading a cut-short or corrupted .npz raises
_DAMAGE = (zipfile.BadZipFile, EOFError, OSError, KeyError, ValueError, UnicodeDecodeError)


def _read(path: Path) -> tuple[dict, dict]:
    """Header and arrays of the checkpoint at ``path`` (every array read, so damage shows here)."""
    with open(path, "rb") as fh, np.load(fh) as data:  # our own handle: closed even when np.load fails
        header = json.loads(bytes(data["__header__"]).decode())
        state = {k[2:]: data[k] for k in data.files if k.startswith("a_")}
    if not isinstance(header, dict) or "step" not in header or "meta" not in header:
        raise ValueError("header without step/meta")
    return header, state
