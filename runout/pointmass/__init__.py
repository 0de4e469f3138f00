"""The point-mass runout model (paper §4(1); Maeno & Nishimura 1988, Nohguchi 1989, Takeuchi et al. 1997).

A mass point slides on the terrain z = f(x, y) with Coulomb friction, viscous and turbulent resistance,
the centripetal term, changing mass and lateral spreading by branching sub-points; each is an effect of
the scene, and the kernel calls only the listed ones' laws (the others' slots hold no-ops). See
docs/pointmass.md.

Modules: :mod:`.layout` (array layouts and tuple names), :mod:`.protocol` (what an effect declares),
:mod:`.resistance`, :mod:`.entrainment`, :mod:`.spreading` (effects: schema, packing, laws, slot
dispatchers), :mod:`.effects` (registry), :mod:`.surfaces` (terrain codes), :mod:`.dynamics` (equations
of motion), :mod:`.steppers`, :mod:`.events`, :mod:`.point`, :mod:`.kernel` (integration),
:mod:`.rasterize` (hazard rasters), :mod:`.model`, :mod:`.inputs`, :mod:`.simulation`, :mod:`.products`,
:mod:`.figure`, :mod:`.scene` (the ``pointmass`` model), :mod:`.ensemble`, :mod:`.sweep`,
:mod:`.sweep_figure` (ensembles and sweeps), :mod:`.component` (Landlab), :mod:`.api` (scripting),
:mod:`.bench` (``runout bench pointmass``).
"""
