"""The output folder of a run: a run owns its folder.

A run writes ``scene.toml`` (the validated scene) into its folder *first* and ``summary.json`` *last*, so
that a folder with ``scene.toml`` but no ``summary.json`` is an unfinished run (``--resume`` continues it)
and a folder with both is a finished one. Before a new run starts, :func:`claim_output_dir` makes sure the
folder holds no other run's products: frames, checkpoints or a summary of an earlier run left beside the
new ones would mix two runs (and checkpoint pruning, which keeps the highest step numbers, would delete
the new run's checkpoints).

- a new or empty folder, or one without ``scene.toml``/``summary.json`` (not a run folder: files there
  are left alone and the products are added beside them), is used as it is;
- a folder holding an earlier run of the *same* scene is cleared (the run is made again);
- a folder holding *another* scene's run is refused unless ``overwrite`` is set, which clears it first.

A folder that holds one of the scene's own input files (its DEM, release shapefile, the scene file
itself) is never cleared.
"""

from __future__ import annotations

import os
import shutil
import tomllib
from pathlib import Path

from runout.errors import InputError

#: files whose presence marks a folder as a run folder
RUN_MARKERS = ("scene.toml", "summary.json")


def check_writable(directory: str | os.PathLike) -> Path:
    """Return ``directory`` as a path after checking that a run could write there.

    Raises
    ------
    InputError
        If ``directory`` is a file, lies under a file, or its nearest existing folder is not writable.
    """
    path = Path(directory)
    if path.exists() and not path.is_dir():
        raise InputError(f"output folder {path}: is a file, not a folder; choose a folder with --out")
    existing = path.absolute()
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise InputError(f"output folder {path}: {existing} is a file, so no folder can be made under it; "
                         "choose another folder with --out")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise InputError(f"output folder {path}: {existing} is not writable; choose another folder with --out")
    return path


def is_run_folder(directory: Path) -> bool:
    """True when ``directory`` holds the products of a run (``scene.toml`` or ``summary.json``)."""
    return any((directory / name).is_file() for name in RUN_MARKERS)


def same_scene(directory: Path, scene_toml: str) -> bool:
    """True when ``directory/scene.toml`` holds the same validated scene as the text ``scene_toml``."""
    try:
        old = tomllib.loads((directory / "scene.toml").read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return False
    return old == tomllib.loads(scene_toml)


def input_files_inside(directory: Path, values) -> list[Path]:
    """The existing files named by string values anywhere in ``values`` that lie inside ``directory``."""
    root = directory.resolve()
    found: list[Path] = []

    def walk(node) -> None:
        if isinstance(node, dict):
            for item in node.values():
                walk(item)
        elif isinstance(node, (list, tuple)):
            for item in node:
                walk(item)
        elif isinstance(node, str) and node and "\n" not in node:
            try:
                candidate = Path(node).resolve()
            except (OSError, RuntimeError):
                return
            if candidate.is_file() and candidate.is_relative_to(root):
                found.append(candidate)

    walk(values)
    return found


def clear(directory: Path) -> None:
    """Remove everything inside ``directory`` (the folder itself stays)."""
    for entry in directory.iterdir():
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink()


def claim_output_dir(directory: str | os.PathLike, *, scene_toml: str, inputs, source: str,
                     overwrite: bool = False) -> str | None:
    """Prepare ``directory`` for a new run of the scene whose validated TOML is ``scene_toml``.

    Parameters
    ----------
    directory : path
        The output folder (created if missing).
    scene_toml : str
        :meth:`runout.scene.load.Scene.to_toml` of the scene to run.
    inputs : dict
        The scene as plain data (its file paths must not lie in a folder that is cleared).
    source : str
        The scene's source (a file path or ``embedded:NAME``), also an input.
    overwrite : bool
        Clear a folder that holds another scene's run instead of refusing.

    Returns
    -------
    str or None
        A one-line note when an earlier run was cleared, else ``None``.

    Raises
    ------
    InputError
        If the folder holds another scene's run and ``overwrite`` is false, or if it would have to be
        cleared but holds one of the scene's input files.
    """
    path = check_writable(directory)
    if not path.is_dir() or not any(path.iterdir()):
        path.mkdir(parents=True, exist_ok=True)
        return None
    if not is_run_folder(path):
        return None
    same = same_scene(path, scene_toml)
    if not same and not overwrite:
        raise InputError(f"output folder {path}: holds the products of another scene (its scene.toml differs); "
                         "choose another folder with --out, or pass --overwrite to clear it first")
    files = input_files_inside(path, [inputs, source])
    if files:
        raise InputError(f"output folder {path}: holds an earlier run but also the input file {files[0]}; "
                         "it cannot be cleared: choose another folder with --out")
    clear(path)
    return (f"output folder {path}: cleared the earlier run of "
            f"{'this scene' if same else 'another scene (--overwrite)'}")
