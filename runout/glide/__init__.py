"""The paper's snow-glide study (§5): from a simulated glide to the glide and creep factors N and K,
from many runs to a regression μ_p = c1 N + c2 K + c0, and from measured N and K back to a plastic
viscosity for full-depth avalanche simulations (docs/glide.md).

Modules: :mod:`~runout.glide.factors` (eqs 9–11), :mod:`~runout.glide.regression` (least squares with the
ANOVA table, the paper's published formula, the inverse), :mod:`~runout.glide.snow` (the snow-property
table), :mod:`~runout.glide.study` (runs of the glide box), :mod:`~runout.glide.calibrate`,
:mod:`~runout.glide.figures`, :mod:`~runout.glide.report`, :mod:`~runout.glide.bench`.
"""
