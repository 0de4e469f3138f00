r"""MPS weight function and the lattice constants n0 and lambda.

.. math::

    w(r) = \frac{r_e}{r} - 1 \quad (0 < r < r_e), \qquad w = 0 \text{ otherwise}

(Koshizuka & Oka 1996). The reference number density and the Laplacian constant come from a perfect
square (2-D) or cubic (3-D) lattice of spacing :math:`l_0` around a particle:

.. math::

    n^0 = \sum_{j \ne i} w(|r_{ij}|), \qquad
    \lambda = \frac{\sum_{j \ne i} |r_{ij}|^2 w(|r_{ij}|)}{\sum_{j \ne i} w(|r_{ij}|)}

2-D: :math:`r_e = 2.1 l_0` gives :math:`n^0 = 6.5397`; :math:`r_e = 3.1 l_0` gives
:math:`n^0 = 18.9764`, :math:`\lambda = 2.4485 l_0^2` (physics.md §4.4).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def weight(r, re):
    """Weight :math:`w(r) = r_e/r - 1` for :math:`r < r_e`, else 0 (``r`` > 0)."""
    if r >= re:
        return 0.0
    return re / r - 1.0


def lattice_sums(dim: int, re_over_l0: float) -> tuple[float, float, int]:
    """``(n0, lambda / l0**2, neighbour count)`` of a perfect lattice with unit spacing.

    Parameters
    ----------
    dim : int
        2 (square lattice) or 3 (cubic lattice).
    re_over_l0 : float
        Radius of influence in units of the spacing.
    """
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim}")
    k = int(np.ceil(re_over_l0)) + 1
    n0 = 0.0
    moment = 0.0
    count = 0
    for offset in itertools.product(range(-k, k + 1), repeat=dim):
        r = float(np.sqrt(sum(o * o for o in offset)))
        if r == 0.0 or r >= re_over_l0:
            continue
        w = re_over_l0 / r - 1.0
        n0 += w
        moment += r * r * w
        count += 1
    return n0, moment / n0, count


@dataclass(frozen=True)
class LatticeConstants:
    """Lattice constants of one resolution: radii, n0 and lambda for each operator.

    Attributes
    ----------
    dim : int
    l0 : float
        Particle spacing (m).
    re_n, re_lap : float
        Radii of influence (m) of number density/gradient and of the Laplacian.
    n0 : float
        Reference number density with ``re_n``.
    n0_lap : float
        Reference number density with ``re_lap`` (normalises the Laplacian).
    lam : float
        :math:`\\lambda` (m^2) with ``re_lap``.
    count0 : int
        Neighbour count of a lattice particle within ``re_n``.
    """

    dim: int
    l0: float
    re_n: float
    re_lap: float
    n0: float
    n0_lap: float
    lam: float
    count0: int

    @classmethod
    def build(cls, dim: int, l0: float, re_n_ratio: float = 2.1, re_lap_ratio: float = 3.1):
        n0, _, count0 = lattice_sums(dim, re_n_ratio)
        n0_lap, lam, _ = lattice_sums(dim, re_lap_ratio)
        return cls(dim, float(l0), re_n_ratio * l0, re_lap_ratio * l0, n0, n0_lap, lam * l0 * l0, count0)

    @property
    def laplacian_factor(self) -> float:
        """:math:`2d / (\\lambda n^0)` (1/m^2) of the Laplacian with ``re_lap``."""
        return 2.0 * self.dim / (self.lam * self.n0_lap)
