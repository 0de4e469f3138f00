"""mps: particle methods, independent of any scene format.

Three sibling subpackages: :mod:`mps.core` (what every particle method shares: the Verlet neighbour
list and the VTK frame series), :mod:`mps.fluid` (the moving-particle semi-implicit fluid: operators,
stages, solver, cases) and :mod:`mps.granular` (the distinct-element solver). ``fluid`` and ``granular``
import ``core`` and never each other; ``mps`` imports only :mod:`dem_terrains` (terrains, errors, atomic
output). Scenes (TOML) are turned into these objects by :mod:`runout.adapters`.
"""
