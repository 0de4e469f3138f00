"""The thalweg frame (runout from node sets) and the lateral footprint band of point-mass paths."""

import numpy as np
import pytest

from runout.analysis.aimec import cell_centres, runout_along_thalweg
from runout.hazard.footprint import release_width_m, widen
from runout.analysis.frame import ThalwegFrame
from runout.analysis.thalweg import Thalweg
from runout.pointmass.model import MemberResults


def plane_terrain():
    from dem_terrains import InclinedPlane, Terrain

    return Terrain.from_analytic(InclinedPlane(length_m=500.0, width_m=200.0, slope_deg=30.0, spacing_m=5.0,
                                               z0_m=400.0, runout_length_m=100.0))


def test_frame_runout_equals_the_raster_analysis():
    """ThalwegFrame.runout (nodes projected once) gives exactly runout_along_thalweg on the same field,
    with and without a start mask; the band and the thalweg ends exclude nodes as the raster analysis."""
    rng = np.random.default_rng(7)
    terrain = plane_terrain()
    line = Thalweg.from_points([(20.0, -30.0), (300.0, 10.0), (560.0, 0.0)])
    frame = ThalwegFrame(terrain, line, domain_width_m=120.0)
    field = np.where(rng.random(terrain.grid.number_of_nodes) < 0.3, 5.0, 0.0)
    start = np.zeros(field.size, dtype=bool)
    start[rng.choice(field.size, 20, replace=False)] = True
    raster = terrain.to_raster(field)
    x, y = cell_centres(terrain.transform, raster.shape)
    start_raster = terrain.to_raster(start.astype(float)) > 0
    for mask, smask in ((None, None), (start, start_raster)):
        ours = frame.runout(field > 1.0, mask)
        ref = runout_along_thalweg(raster, x, y, 25.0, line, terrain.surface.elevation, domain_width_m=120.0,
                                   start_mask=smask)
        assert ours.to_dict() == pytest.approx(ref.to_dict(), rel=1e-12, abs=1e-9)
    assert frame.s_max(field > 1.0) == pytest.approx(ours.s_runout_m)
    with pytest.raises(ValueError, match="no node above"):
        frame.runout(np.zeros(field.size, dtype=bool))


def _results(nodes_per_member, speeds_per_member, n_nodes):
    counts = [len(n) for n in nodes_per_member]
    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    out = np.zeros((len(counts), 40))
    return MemberResults(out=out, visit_offsets=offsets,
                         visit_nodes=np.concatenate(nodes_per_member).astype(np.int64),
                         visit_speeds=np.concatenate(speeds_per_member).astype(float), records=None,
                         counters=None, n_nodes=n_nodes)


def test_band_is_lateral_keeps_the_speed_and_adds_the_release():
    """A straight path along x becomes a band of the given width across it, not longer than the path;
    a diagonal path is covered without holes; an isolated node stays a node; the release is reached
    with speed 0 where no band covers it."""
    terrain = plane_terrain()
    nrows, ncols = terrain.shape
    dx = terrain.cell_size_m
    j0 = nrows // 2
    straight = np.array([j0 * ncols + i for i in range(10, 60)])
    speeds = np.linspace(1.0, 20.0, straight.size)
    diag = np.array([(5 + k) * ncols + 20 + k for k in range(25)])
    release = np.array([2 * ncols + 2, 2 * ncols + 3])
    res = _results([straight, diag, np.array([j0 * ncols + 80])], [speeds, np.full(diag.size, 3.0), [7.0]],
                   terrain.grid.number_of_nodes)
    wide = widen(res, terrain, 30.0, release)
    # member 0: rows j0 - 3 ... j0 + 3 (half width 15 m = 3 cells), columns 10 ... 59 only
    nodes, v = wide.visits(0)
    rows, cols = nodes // ncols, nodes % ncols
    band = ~np.isin(nodes, release)
    assert set(rows[band]) == set(range(j0 - 3, j0 + 4))
    assert cols[band].min() == 10 and cols[band].max() == 59
    assert band.sum() == 7 * 50
    for i in (10, 33, 59):  # every node across the band has the speed of the path node
        assert np.allclose(v[band][cols[band] == i], speeds[i - 10])
    assert np.all(v[~band] == 0.0) and np.all(np.isin(release, nodes))
    assert np.unique(nodes).size == nodes.size  # distinct
    # member 1: every node within 12 m of the diagonal (inside its ends) is covered
    nodes1, _ = wide.visits(1)
    jj, ii = np.mgrid[0:nrows, 0:ncols]
    t = ((ii - 20) + (jj - 5)) / 2.0
    dist = np.abs((ii - 20) - (jj - 5)) / np.sqrt(2.0) * dx
    inside = (t >= 0) & (t <= 24) & (dist <= 12.0)
    assert np.all(np.isin((jj * ncols + ii)[inside], nodes1))
    nodes2, v2 = wide.visits(2)
    assert sorted(nodes2) == sorted([j0 * ncols + 80, *release]) and v2.max() == 7.0
    # width 0: the path's nodes and the release only
    thin = widen(res, terrain, 0.0, release)
    assert set(thin.visits(0)[0]) == set(straight) | set(release)


def test_release_width_across_the_fall_line():
    from dem_terrains.release import release_rectangle

    terrain = plane_terrain()
    release_rectangle(terrain, 100.0, 160.0, -40.0, 40.0, 1.0)
    # 13 x 17 nodes; fall line along +x: length 13 cells, width = area / length = 17 cells
    assert release_width_m(terrain) == pytest.approx(17 * 5.0)
