"""Error types of the project, re-exported from :mod:`dem_terrains.errors` (the base layer defines them
so that every package can raise them; ``runout.errors.InputError is dem_terrains.errors.InputError``)."""

from dem_terrains.errors import InputError, SimulationError

__all__ = ["InputError", "SimulationError"]
