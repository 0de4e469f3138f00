"""Landlab component of the depth-averaged flow model.

:class:`AvalancheFlow` runs one flow from the release thickness on a Landlab raster grid and writes the
hazard fields at the nodes. The terrain is the grid's ``topographic__elevation`` through the bicubic
sampler, or a given :class:`dem_terrains.Terrain` on the same grid (analytic terrains keep their exact
formula). ``run_one_step()`` does the work and no I/O.
"""

from __future__ import annotations

import numpy as np
from landlab import Component

from runout.errors import InputError


class AvalancheFlow(Component):
    r"""Depth-averaged avalanche flow on a raster grid (docs/flow.md).

    Conservative form on the horizontal raster, with H = h / cos θ and the horizontal components
    (u, v) of the surface-tangent velocity (c = cos θ, M = I - c² ∇z ∇zᵀ, η = z + c² H):

    .. math::

        \partial_t H + \nabla\cdot(H\mathbf u) = 0, \qquad
        \partial_t(H\mathbf u) + \nabla\cdot(H\mathbf u\mathbf u) = -g H M\nabla\eta
        - \frac{\tau_b}{\rho} W \frac{\mathbf u}{|\mathbf U|}

    (exactly the slope-aligned shallow-flow equations on an inclined plane; Savage & Hutter 1989), solved
    by finite volumes (HLL, hydrostatic reconstruction, MUSCL, Heun) with the friction law of the effects.

    Parameters
    ----------
    grid : RasterModelGrid
        Grid with ``topographic__elevation`` (m) and ``snow__release_depth`` (m, slope-normal) at nodes.
    terrain : dem_terrains.Terrain, optional
        Terrain whose grid is ``grid``.
    effects : dict
        ``{name: {parameter: value}}`` as a scene's ``[effects]`` (exactly one friction law).
    numerics : dict, optional
        As a scene's ``[numerics]``.
    density_kg_per_m3 : float
        Flow density rho (pressure rho |U|² / 1000 kPa).

    Examples
    --------
    >>> from dem_terrains import InclinedPlane, Terrain
    >>> from dem_terrains.release import release_rectangle
    >>> terrain = Terrain.from_analytic(InclinedPlane(length_m=200, width_m=60, slope_deg=30,
    ...                                                spacing_m=5, z0_m=150))
    >>> _ = release_rectangle(terrain, 20, 40, -10, 10, thickness_m=1.0)
    >>> flow = AvalancheFlow(terrain.grid, terrain=terrain, effects={"coulomb_friction": {"mu": 0.8}})
    >>> flow.run_one_step()
    >>> flow.summary["end_reason"]   # tan 30° < 0.8: the pile never moves
    'at_rest'
    >>> float(terrain.grid.at_node["avalanche__max_speed"].max())
    0.0
    """

    _name = "AvalancheFlow"
    _unit_agnostic = False
    _cite_as = """@article{savage1989,
  author = {Savage, S. B. and Hutter, K.},
  title = {The motion of a finite mass of granular material down a rough incline},
  journal = {Journal of Fluid Mechanics}, volume = {199}, pages = {177--215}, year = {1989}
}
@article{audusse2004,
  author = {Audusse, E. and Bouchut, F. and Bristeau, M.-O. and Klein, R. and Perthame, B.},
  title = {A fast and stable well-balanced scheme with hydrostatic reconstruction for shallow water flows},
  journal = {SIAM Journal on Scientific Computing}, volume = {25}, pages = {2050--2065}, year = {2004}
}"""
    _info = {
        "topographic__elevation": {
            "dtype": float, "intent": "in", "optional": False, "units": "m", "mapping": "node",
            "doc": "land surface elevation; closed nodes are nodata (walls)",
        },
        "snow__release_depth": {
            "dtype": float, "intent": "in", "optional": False, "units": "m", "mapping": "node",
            "doc": "release thickness measured normal to the slope",
        },
        "snow__erodible_depth": {
            "dtype": float, "intent": "in", "optional": True, "units": "m", "mapping": "node",
            "doc": "erodible snow thickness (entrainment effect without polygons)",
        },
        "avalanche__flow_thickness": {
            "dtype": float, "intent": "out", "optional": False, "units": "m", "mapping": "node",
            "doc": "slope-normal flow thickness at the end of the run (the deposit)",
        },
        "avalanche__max_flow_thickness": {
            "dtype": float, "intent": "out", "optional": False, "units": "m", "mapping": "node",
            "doc": "largest slope-normal flow thickness of the run",
        },
        "avalanche__max_speed": {
            "dtype": float, "intent": "out", "optional": False, "units": "m/s", "mapping": "node",
            "doc": "largest speed along the surface of the run (where thicker than the peak threshold)",
        },
        "avalanche__max_pressure": {
            "dtype": float, "intent": "out", "optional": False, "units": "kPa", "mapping": "node",
            "doc": "largest dynamic pressure rho |U|^2 / 1000 of the run",
        },
        "avalanche__arrival_time": {
            "dtype": float, "intent": "out", "optional": False, "units": "s", "mapping": "node",
            "doc": "first time the thickness exceeded the peak threshold (NaN: never)",
        },
        "avalanche__footprint": {
            "dtype": float, "intent": "out", "optional": False, "units": "-", "mapping": "node",
            "doc": "1 where the flow passed (peak pressure > 1 kPa), else 0",
        },
    }

    def __init__(self, grid, *, terrain=None, effects=None, numerics=None, density_kg_per_m3: float = 200.0):
        super().__init__(grid)
        self.initialize_output_fields()
        from runout.flow.effects import EFFECTS
        from runout.flow.scene import NUMERICS
        from runout.flow.solver import FlowModel, Numerics
        from runout.scene.schema import Context

        ctx = Context(source="AvalancheFlow")
        effects_s = EFFECTS.table_spec().check(effects or {}, "effects", ctx)
        numerics_s = NUMERICS.check(numerics or {}, "numerics", ctx)
        if terrain is None:
            from runout.flow.geometry import grid_terrain

            terrain = grid_terrain(grid)
        if terrain.grid is not grid:
            raise InputError("AvalancheFlow: terrain.grid must be the component's grid")
        self._terrain = terrain
        self._model = FlowModel(terrain, EFFECTS.build(effects_s), Numerics.from_section(numerics_s),
                                density_kg_per_m3=density_kg_per_m3)
        self.summary: dict = {}
        self.result = None

    @property
    def model(self):
        """The :class:`runout.flow.solver.FlowModel` the component runs."""
        return self._model

    def run_one_step(self):
        """Run the flow from ``snow__release_depth`` and fill the output fields (no I/O)."""
        result = self._model.run(self._grid.at_node["snow__release_depth"])
        at = self._grid.at_node
        at["avalanche__flow_thickness"][:] = result.final_thickness_m
        at["avalanche__max_flow_thickness"][:] = result.peak_thickness_m
        at["avalanche__max_speed"][:] = result.peak_speed_mps
        at["avalanche__max_pressure"][:] = result.peak_pressure_kpa
        at["avalanche__arrival_time"][:] = result.arrival_time_s
        at["avalanche__footprint"][:] = (result.peak_pressure_kpa > 1.0).astype(float)
        self.result = result
        self.summary = dict(result.summary)
