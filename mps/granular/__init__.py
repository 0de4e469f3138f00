"""Granular (distinct-element) particles with rolling resistance: the paper's surface avalanche (§4(2)).

Contact laws (:mod:`~mps.granular.laws`), contact lists, walls, packing, the time-step rule and
:class:`mps.granular.solver.GranularSolver` (particle arrays, contact lists and ordered stages). The
model ``granular`` (scene schema, effects, cases, :class:`~runout.adapters.granular.simulation.Simulation`,
products, ``runout bench granular``) is in :mod:`runout.adapters.granular`; see ``docs/granular.md``.
"""
