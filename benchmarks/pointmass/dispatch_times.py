"""Compile time (cold and warm numba cache) of the point-mass kernel per effect combination.

Usage::

    PYTHONPATH=$PWD python benchmarks/pointmass/dispatch_times.py [--cold] COMBO ...

Each combination runs in a fresh process (``--cold``: the numba cache files of ``runout/pointmass`` are
deleted first): the wall time of the first ``run_path`` (imports excluded) is the compile (cold) or
cache-load (warm) time; a second call gives the run time itself. Combinations: ``none``, ``f``
(friction), ``fc`` (+ curvature), ``fcd`` (+ viscous and turbulent drag), ``fcde`` (+ entrainment),
``all`` (+ spreading), ``dem`` (avaKot, friction + curvature + Voellmy, bicubic sampler).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
COMBOS = {
    "none": (), "f": ("friction",), "fc": ("friction", "curvature"),
    "fcd": ("friction", "curvature", "viscous_drag", "turbulent_drag"),
    "fcde": ("friction", "curvature", "viscous_drag", "turbulent_drag", "entrainment"),
    "all": ("friction", "curvature", "viscous_drag", "turbulent_drag", "entrainment", "spreading"),
}


def _child(combo: str) -> dict:
    t_imp = time.perf_counter()
    from runout.accuracy import effect_probes as P
    from runout.pointmass.simulation import run_path

    if combo == "dem":
        from runout.pointmass.bench import _dem_scene

        scene = _dem_scene(ROOT / "examples" / "avaframe" / "avaKot")
    else:
        scene = P.pointmass_scene(COMBOS[combo], t_max_s=2.0)
    imports = time.perf_counter() - t_imp
    t0, c0 = time.perf_counter(), time.process_time()
    run_path(scene)
    first, first_cpu = time.perf_counter() - t0, time.process_time() - c0
    t0 = time.perf_counter()
    run_path(scene)
    second = time.perf_counter() - t0
    return {"combo": combo, "imports_s": imports, "first_call_s": first, "first_call_cpu_s": first_cpu,
            "second_call_s": second}


def main(argv: list[str]) -> int:
    if argv and argv[0] == "--child":
        print(json.dumps(_child(argv[1])))
        return 0
    cold = "--cold" in argv
    combos = [a for a in argv if not a.startswith("--")] or list(COMBOS) + ["dem"]
    for combo in combos:
        if cold:
            for f in (ROOT / "runout" / "pointmass" / "__pycache__").glob("*.nb*"):
                f.unlink()
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        res = subprocess.run([sys.executable, __file__, "--child", combo], capture_output=True, text=True,
                             env=env, check=True)
        row = json.loads(res.stdout.strip().splitlines()[-1])
        load = os.getloadavg()[0]
        print(f"{combo:5s} {'cold' if cold else 'warm'}: first call {row['first_call_s']:6.2f} s "
              f"(cpu {row['first_call_cpu_s']:.2f} s), "
              f"second {row['second_call_s']:.3f} s (imports {row['imports_s']:.1f} s; load {load:.2f})",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
