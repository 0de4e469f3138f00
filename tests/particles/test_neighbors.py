"""Cell-list CSR neighbour search against brute force, periodic axes, skin and determinism."""

import numpy as np
import pytest

from mps.core.neighbors import NeighborList, neighbor_csr


def brute(points, radius, periodic_length=None):
    d = points[None, :, :] - points[:, None, :]
    if periodic_length is not None:
        d[..., 0] -= periodic_length * np.floor(d[..., 0] / periodic_length + 0.5)
    dist = np.sqrt((d ** 2).sum(-1))
    np.fill_diagonal(dist, np.inf)
    return [set(np.nonzero(row < radius)[0]) for row in dist]


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("periodic", [False, True])
def test_matches_brute_force(dim, periodic):
    rng = np.random.default_rng(dim * 10 + periodic)
    size = np.array([3.0, 1.0, 1.0][:dim])
    points = rng.random((400, dim)) * size
    kwargs = {}
    if periodic:
        kwargs = dict(periodic=[True] + [False] * (dim - 1), box_lo=np.zeros(dim), box=size)
    indptr, indices = neighbor_csr(points, 0.25, **kwargs)
    expected = brute(points, 0.25, size[0] if periodic else None)
    assert indptr[-1] == sum(len(e) for e in expected)
    for i in range(len(points)):
        row = indices[indptr[i]:indptr[i + 1]]
        assert len(set(row)) == len(row) and set(row) == expected[i]


def test_order_is_deterministic_and_sparse_clouds_are_handled():
    rng = np.random.default_rng(3)
    points = rng.random((300, 2))
    points[0] = [1e4, 1e4]  # a far splash particle must not blow up the cell grid
    a = neighbor_csr(points, 0.1)
    b = neighbor_csr(points.copy(), 0.1)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    assert a[0][1] == 0  # the far particle has no neighbours
    expected = brute(points, 0.1)
    assert all(set(a[1][a[0][i]:a[0][i + 1]]) == expected[i] for i in range(300))


def test_skin_list_rebuilds_only_after_half_skin_motion():
    rng = np.random.default_rng(4)
    points = rng.random((200, 2))
    nl = NeighborList(0.1, skin=0.02)
    assert nl.update(points) and nl.builds == 1
    shift = np.array([0.009, 0.0])
    assert not nl.update(points + shift)
    assert nl.update(points + 1.3 * shift) and nl.builds == 2
    assert nl.update(points, force=True) and nl.builds == 3


def test_bad_arguments():
    with pytest.raises(ValueError, match=r"shape \(N, 2\) or \(N, 3\)"):
        neighbor_csr(np.zeros((3, 4)), 1.0)
    with pytest.raises(ValueError, match="radius"):
        neighbor_csr(np.zeros((3, 2)), 0.0)
    with pytest.raises(ValueError, match="box_lo and box"):
        neighbor_csr(np.zeros((3, 2)), 1.0, periodic=[True, False])
