"""Main path of the three AvaFrame examples with the examples' own friction, drag and numerics.

Usage::

    PYTHONPATH=$PWD python benchmarks/pointmass/examples_main_path.py

Prints, per example (``examples/ava*.toml``: terrain, release, effects and numerics of the hazard
scene, friction as written there, before calibration), the horizontal runout of the main path, its
end reason and the number of steps with a negative normal force; once as written (the examples say
``lift_off = "continue"``) and once with the default ``lift_off = "end"``.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    from runout.pointmass.simulation import run_path
    from runout.scene.load import validate

    for name in ("avaKot", "avaGar", "avaAlr"):
        data = tomllib.loads((ROOT / "examples" / f"{name}.toml").read_text())
        for lift in (data["numerics"].get("lift_off", "end"), "end"):
            parts = {k: data[k] for k in ("terrain", "release", "effects", "numerics")}
            parts["numerics"] = {**parts["numerics"], "lift_off": lift}
            scene = validate({"model": "pointmass", **parts}, base_dir=ROOT / "examples", source=name)
            s = run_path(scene).summary()
            print(f"{name}: lift_off = {lift!r}: runout {s['runout_length_m']:.1f} m, {s['end_reason']}, travel "
                  f"angle {s['travel_angle_deg']:.2f} deg, {s['lift_off_steps']} steps with N < 0", flush=True)


if __name__ == "__main__":
    main()
