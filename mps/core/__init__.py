"""Infrastructure shared by the particle methods: neighbour search (:mod:`~mps.core.neighbors`) and
VTK frame series (:mod:`~mps.core.vtk_series`)."""
