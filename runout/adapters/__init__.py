"""Scene adapters: the models whose solvers live in :mod:`mps`, seen from the application.

Each adapter declares the scene schema and the effects of its model, turns a validated scene into plain
:mod:`mps` objects, runs them and writes the products: :mod:`runout.adapters.mps` (model ``mps``) and
:mod:`runout.adapters.granular` (model ``granular``). Their embedded scenes are in ``scenes/`` next to
them.
"""
