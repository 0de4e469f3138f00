"""Model ``granular``: :mod:`~runout.adapters.granular.schema`, :mod:`~runout.adapters.granular.effects`
(contact laws and their pair constants), :mod:`~runout.adapters.granular.cases` (geometry of a scene),
:class:`~runout.adapters.granular.simulation.Simulation` (a validated scene turned into a running
:class:`mps.granular.solver.GranularSolver`), :mod:`~runout.adapters.granular.products`,
:mod:`~runout.adapters.granular.model` (registration) and :mod:`~runout.adapters.granular.bench`."""
