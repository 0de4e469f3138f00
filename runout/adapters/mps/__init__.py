"""Model ``mps``: :mod:`~runout.adapters.mps.schema`, :mod:`~runout.adapters.mps.effects`,
:mod:`~runout.adapters.mps.build` (scene -> :class:`mps.fluid.solver.Simulation`),
:mod:`~runout.adapters.mps.run` (products), :mod:`~runout.adapters.mps.model` (registration) and
:mod:`~runout.adapters.mps.bench` (``runout bench mps``)."""
