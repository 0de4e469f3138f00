"""The scene factory of the MPS tests (``from mps_factory import mps_scene``; tests/ is on the path of
every test module)."""

from runout.scene.load import validate


def scene_dict(case: dict, *, effects: dict, numerics: dict, fluid: dict | None = None, **extra) -> dict:
    """A plain scene dict of the mps model (no files: products off unless asked)."""
    data = {"model": "mps", "case": case, "effects": effects, "numerics": numerics,
            "fluid": fluid or {"density_kg_per_m3": 1000.0},
            "output": {"figures": False, "frames": False, "snapshots": 0}}
    data.update(extra)
    return data


def mps_scene(case: dict, *, effects: dict, numerics: dict, fluid: dict | None = None, **extra):
    """The validated scene of :func:`scene_dict`."""
    return validate(scene_dict(case, effects=effects, numerics=numerics, fluid=fluid, **extra))
