"""Digest the products of the embedded scenes, to prove a restructuring keeps results bit-identical.

Usage::

    python benchmarks/regression/digest.py write  OUT.json [SCENE ...]   # run the scenes, store digests
    python benchmarks/regression/digest.py check  REF.json [SCENE ...]   # run them again, compare

Each scene runs with ``runout simulate NAME --out DIR`` in a fresh folder. Every product file is hashed
(SHA-256) except figures and the records that carry wall times or versions; ``summary.json`` is hashed
after removing its timing and version keys. ``check`` prints one line per file that differs and exits 1
if any does.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

DEFAULT_SCENES = [
    "valley", "valley_runout", "valley_terrain", "couette", "poiseuille", "hydrostatic", "film",
    "dam_break", "glide_box", "grid", "rolling_check", "granular_terrain", "compare_plane",
    "hazard_parabola",
]
SKIP_SUFFIXES = {".png", ".pdf", ".svg"}
SKIP_NAMES = {"scene.toml"}
TIMING_WORDS = ("wall", "elapsed", "version", "compile", "created", "date", "seconds", "timing", "per_s",
                "rate", "cpu", "threads", "host")


def _clean(value):
    """Drop the keys of a summary that measure the machine, not the result."""
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in sorted(value.items())
                if not any(w in k.lower() for w in TIMING_WORDS)}
    if isinstance(value, list):
        return [_clean(v) for v in value]
    return value


def _digest_file(path: Path) -> str:
    if path.name == "summary.json" or path.suffix == ".json":
        data = _clean(json.loads(path.read_text()))
        return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()
    return hashlib.sha256(path.read_bytes()).hexdigest()


def run_scene(name: str, out: Path) -> dict[str, str]:
    """Run one embedded scene into ``out`` and return {relative file: digest}."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_WAIT_POLICY="PASSIVE", MPLBACKEND="Agg")
    subprocess.run(["runout", "simulate", name, "--out", str(out)], check=True, env=env,
                   stdout=subprocess.DEVNULL)
    digests = {}
    for path in sorted(out.rglob("*")):
        if path.is_file() and path.suffix not in SKIP_SUFFIXES and path.name not in SKIP_NAMES:
            digests[str(path.relative_to(out))] = _digest_file(path)
    return digests


def main(argv: list[str]) -> int:
    if len(argv) < 2 or argv[0] not in {"write", "check"}:
        print(__doc__)
        return 2
    mode, ref = argv[0], Path(argv[1])
    scenes = argv[2:] or DEFAULT_SCENES
    result = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in scenes:
            result[name] = run_scene(name, Path(tmp) / name)
            print(f"{name}: {len(result[name])} files", flush=True)
    if mode == "write":
        ref.write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
        return 0
    stored = json.loads(ref.read_text())
    bad = 0
    for name in scenes:
        old, new = stored.get(name, {}), result[name]
        for f in sorted(set(old) | set(new)):
            if old.get(f) != new.get(f):
                bad += 1
                print(f"DIFFERS {name}/{f}: {'missing' if f not in new else 'new' if f not in old else 'changed'}")
    print("bit-identical" if not bad else f"{bad} files differ")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
