"""Lattice constants and the particle operators on linear and quadratic fields."""

import numpy as np
import pytest

from mps.core.neighbors import neighbor_csr
from mps.fluid import operators as ops
from mps.fluid.geometry import lattice_points
from mps.fluid.particles import DUMMY, FLUID, WALL
from mps.fluid.weights import LatticeConstants, lattice_sums

NOPER = np.zeros(3, dtype=np.bool_)
BOX = np.ones(3)


@pytest.mark.parametrize("dim, re, n0, lam", [
    (2, 2.1, 6.5397, None),          # physics.md 4.4
    (2, 3.1, 18.9764, 2.4485),       # physics.md 4.4
    (3, 2.1, 14.4186, 1.7017),       # computed here (cubic lattice), 4 decimals
    (3, 3.1, 54.3212, 3.2434),
])
def test_lattice_constants(dim, re, n0, lam):
    got_n0, got_lam, _ = lattice_sums(dim, re)
    assert got_n0 == pytest.approx(n0, abs=5e-5)
    if lam is not None:
        assert got_lam == pytest.approx(lam, abs=5e-5)


def test_lattice_neighbour_counts():
    assert lattice_sums(2, 2.1)[2] == 12
    assert lattice_sums(2, 3.1)[2] == 28
    assert lattice_sums(3, 2.1)[2] == 32


def _block(dim, n=12, l0=1.0, jitter=0.0, rng=None):
    x = lattice_points([0.0] * dim, [n * l0] * dim, l0)
    if jitter:
        x = x + rng.uniform(-jitter, jitter, x.shape) * l0
    return x


def _interior(x, dim, n, margin):
    return np.all((x > margin) & (x < n - margin), axis=1)


@pytest.mark.parametrize("dim", [2, 3])
def test_operators_exact_on_linear_fields_in_the_lattice_interior(dim):
    """Gradient (min-pressure form) and divergence are exact for linear fields (1e-12 relative)."""
    n = 12 if dim == 2 else 9
    k = LatticeConstants.build(dim, 1.0)
    x = _block(dim, n)
    indptr, indices = neighbor_csr(x, k.re_lap)
    kind = np.full(len(x), FLUID, dtype=np.int8)
    a = np.array([0.7, -1.3, 2.1][:dim])
    phi = x @ a + 5.0
    grad = np.empty((len(x), dim))
    ops.pressure_gradient(x, phi, kind, indptr, indices, k.re_n, k.n0, NOPER, BOX, len(x), grad)
    inner = _interior(x, dim, n, 2.2)
    assert np.max(np.abs(grad[inner] - a)) < 1e-12 * np.abs(a).max()
    A = np.arange(dim * dim, dtype=float).reshape(dim, dim) / 7.0 - 0.4
    u = x @ A.T
    div = np.empty(len(x))
    ops.divergence(x, u, indptr, indices, k.re_n, k.n0, NOPER, BOX, len(x), div)
    assert np.max(np.abs(div[inner] - np.trace(A))) < 1e-12


@pytest.mark.parametrize("dim", [2, 3])
def test_laplacian_exact_on_quadratic_fields_in_the_lattice_interior(dim):
    """<lap phi> = 2d/(lambda n0) sum (phi_j - phi_i) w is exact for quadratics (1e-10 relative)."""
    n = 14 if dim == 2 else 10
    k = LatticeConstants.build(dim, 1.0)
    x = _block(dim, n)
    indptr, indices = neighbor_csr(x, k.re_lap)
    kind = np.full(len(x), FLUID, dtype=np.int8)
    c = np.array([0.3, 1.1, -0.6][:dim])
    phi = (x ** 2) @ c + x[:, 0] * x[:, 1] + 2.0 * x[:, -1]
    lap = np.empty(len(x))
    ops.laplacian(x, phi, kind, indptr, indices, k.re_lap, k.laplacian_factor, NOPER, BOX, len(x), False, lap)
    inner = _interior(x, dim, n, 3.2)
    assert np.max(np.abs(lap[inner] - 2 * c.sum())) < 1e-10 * 2 * np.abs(c).sum()
    # with a spacing of 1 mm the constant scales as 1/l0^2
    k2 = LatticeConstants.build(dim, 1e-3)
    assert k2.laplacian_factor == pytest.approx(k.laplacian_factor * 1e6, rel=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
def test_corrected_velocity_gradient_exact_for_linear_fields_in_a_disordered_cloud(dim, rng):
    n = 10 if dim == 2 else 7
    k = LatticeConstants.build(dim, 1.0)
    x = _block(dim, n, jitter=0.25, rng=rng)
    indptr, indices = neighbor_csr(x, k.re_lap)
    N = len(x)
    kind = np.full(N, FLUID, dtype=np.int8)
    A = rng.normal(size=(dim, dim))
    u = x @ A.T
    grad = np.empty((N, dim, dim))
    zeros = np.zeros((N, dim))
    ops.velocity_gradient(x, u, kind, zeros, np.zeros(N), zeros, np.zeros(N, dtype=np.int8), np.ones(N), 0.0,
                          False, 0.25, indptr, indices, k.re_n, k.n0, NOPER, BOX, N, grad)
    inner = _interior(x, dim, n, 1.5)
    assert np.max(np.abs(grad[inner] - A)) < 1e-10 * np.abs(A).max()
    rate = np.empty(N)
    ops.strain_rate(grad, N, rate)
    D = 0.5 * (A + A.T)
    assert rate[inner][0] == pytest.approx(np.sqrt(2 * np.sum(D * D)), rel=1e-10)
    phi = x @ A[0] + 1.0
    g = np.empty((N, dim))
    ops.corrected_gradient(x, phi, kind, indptr, indices, k.re_n, k.n0, NOPER, BOX, N, g)
    assert np.max(np.abs(g[inner] - A[0])) < 1e-10 * np.abs(A[0]).max()


def test_wall_ghosts_make_the_gradient_exact_for_a_wall_bounded_shear():
    """u = s y above a no-slip wall at y = 0: the ghost velocities reproduce du/dy = s at the first layers."""
    from mps.fluid.geometry import box_walls, fluid_block, wall_layers
    from mps.fluid.particles import ParticleArrays

    l0 = 1.0
    k = LatticeConstants.build(2, l0)
    fluid = fluid_block([0, 0], [10, 8], l0)
    walls = box_walls([0, 0], [10, 8], l0, wall_layers(3.1), [(False, False), (True, False)])
    p = ParticleArrays.concatenate([fluid, walls])
    per = np.array([True, False, False])
    box = np.array([10.0, 1.0, 1.0])
    indptr, indices = neighbor_csr(p.x, k.re_lap, periodic=[True, False], box_lo=[0, 0], box=[10, 1])
    nf = p.n_fluid
    p.u[:nf, 0] = 0.3 * p.x[:nf, 1]
    grad = np.empty((nf, 2, 2))
    ops.velocity_gradient(p.x, p.u, p.kind, p.wall_normal, p.wall_depth, p.wall_velocity, p.wall_slip,
                          np.ones(nf), 0.0, False, 0.25, indptr, indices, k.re_n, k.n0, per, box, nf, grad)
    near = p.x[:nf, 1] < 3.0
    assert np.max(np.abs(grad[near, 0, 1] - 0.3)) < 1e-12
    assert set(np.unique(p.kind)) == {FLUID, WALL, DUMMY}
