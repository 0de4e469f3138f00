"""Fast rungs of the MPS ladders (docs/accuracy.md).

Measured (benchmark): unyielded film L-inf(u/u_s) 2.12 %, 0.94 %, 0.78 %, 0.73 % at h/l0 = 5, 10, 20, 40
(order 1.18 from 5 to 10, then a floor set by the free-surface layer); steady Poiseuille 9.2 %, 2.4 %,
0.78 %, 0.38 % at L/l0 = 5...40 (order 1.9, 1.65, 1.05); transient Poiseuille at L/l0 = 20 against the
series, diffusion numbers 128 ... 8: order 1.09 (backward Euler).
"""

from __future__ import annotations

import math

from runout.accuracy import mps as P


def test_film_error_falls_at_first_order_then_reaches_the_free_surface_floor():
    ladder = P.film_spacing((5, 10, 20))
    e5, e10, e20 = (r.error for r in ladder.rungs)
    assert math.log(e5 / e10) / math.log(2.0) >= 1.0               # measured 1.18
    assert e20 <= e10 < 0.012 and e20 < 0.01                        # benchmarks.md target: < 2 % at 20
    assert ladder.rungs[-1].extra["y_of_max_over_h"] > 0.9          # the largest error is at the surface


def test_poiseuille_spacing_ladder():
    ladder = P.poiseuille_spacing((5, 10, 20))
    assert all(r.fit for r in ladder.rungs)
    assert ladder.order() >= 1.5, ladder.order()                    # measured 1.78 over these rungs
    assert ladder.rungs[-1].error < 0.01


def test_poiseuille_time_step_ladder_is_first_order():
    ladder = P.poiseuille_dt((64.0, 32.0, 16.0, 8.0))
    assert all(r.fit for r in ladder.rungs)
    assert 0.8 <= ladder.order() <= 1.4, ladder.order()
    # the time error alone (against the run at nu dt / l0^2 = 1) halves with the step too
    t_err = [r.extra["time_error_vs_dt1"] for r in ladder.rungs]
    assert all(1.7 < a / b < 2.6 for a, b in zip(t_err, t_err[1:]))
