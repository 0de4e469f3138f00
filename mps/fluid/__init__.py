"""The moving-particle semi-implicit (MPS) fluid: weights and operators, the stages of one step, the
solver, the linear solvers, rheology, and the geometry of the cases (plain arguments, no scenes).

A scene becomes a :class:`~mps.fluid.solver.Simulation` in :mod:`runout.adapters.mps.build`.
"""
