"""Terrain codes of the point-mass kernel: stable codes, the DEM path on the sampler's cell coefficient table.

No kernel is compiled here (the models are built, not run): the DEM runs of test_dem.py and the other
suites run the step these tests set up.
"""

from __future__ import annotations

import numpy as np
from landlab import RasterModelGrid

from dem_terrains import BicubicSampler, ParabolicValley, Terrain
from dem_terrains.raster import grid_transform
from dem_terrains.sampler import bicubic_coeff_kernel, bicubic_kernel
from runout.pointmass.model import Numerics, PointMassModel
from runout.pointmass.surfaces import RETIRED_KERNELS, TERRAIN_KERNELS, terrain_code, uses_table


def _model(surface, grid):
    return PointMassModel(Terrain(grid, surface, transform=grid_transform(grid)), {}, Numerics())


def test_terrain_codes_are_stable_and_the_sampler_uses_the_coefficient_kernel():
    assert TERRAIN_KERNELS[0] is None and RETIRED_KERNELS == (bicubic_kernel,)   # code 0 retired, kept free
    assert TERRAIN_KERNELS.index(bicubic_coeff_kernel) == len(TERRAIN_KERNELS) - 1 == 7   # appended
    s = BicubicSampler(np.zeros((3, 4)), x0_m=0.0, y0_m=0.0, spacing_m=1.0)
    assert s.kernel is bicubic_kernel and terrain_code(s.kernel) is None and terrain_code(None) is None
    assert s.fast_evaluator.kernel is bicubic_coeff_kernel and terrain_code(s.fast_evaluator.kernel) == 7
    assert uses_table(bicubic_coeff_kernel) and not uses_table(bicubic_kernel)
    assert not uses_table(ParabolicValley(length_m=100, width_m=50, slope_deg=30, curvature_per_m=0.01,
                                          spacing_m=10.0).kernel)


def test_dem_model_passes_an_aligned_copy_of_the_coefficient_table():
    rng = np.random.default_rng(40)
    grid = RasterModelGrid((6, 7), xy_spacing=5.0, xy_of_lower_left=(100.0, 200.0))
    grid.add_field("topographic__elevation", rng.normal(300.0, 2.0, grid.number_of_nodes), at="node")
    surface = BicubicSampler.from_grid(grid)
    model = _model(surface, grid)
    assert model.tcode == 7
    assert model.table.shape == (5 * 6, 16) and model.table.flags.writeable and model.table.flags.c_contiguous
    assert model.table.ctypes.data % 64 == 0
    np.testing.assert_array_equal(model.table, surface.fast_evaluator.table)
    np.testing.assert_array_equal(model.fparams, surface.fparams)


def test_analytic_model_passes_no_table():
    valley = ParabolicValley(length_m=100, width_m=50, slope_deg=30, curvature_per_m=0.01, spacing_m=10.0)
    model = _model(valley, valley.to_grid())
    assert model.table is None and model.tcode == 3      # None: the kernel is compiled for the analytic family


def test_unknown_surface_kernel_is_refused():
    from types import SimpleNamespace

    import pytest

    from runout.errors import InputError

    def other_kernel(fparams, table, x, y):
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0

    valley = ParabolicValley(length_m=100, width_m=50, slope_deg=30, curvature_per_m=0.01, spacing_m=10.0)
    surface = SimpleNamespace(kernel=other_kernel, fparams=valley.fparams)
    terrain = SimpleNamespace(name="other", surface=surface, grid=valley.to_grid())
    assert terrain_code(other_kernel) is None
    with pytest.raises(InputError, match="does not know"):
        PointMassModel(terrain, {}, Numerics())
    # the node-table sampler without its coefficient evaluator: refused, not run as another terrain
    dem = BicubicSampler(np.zeros((3, 4)), x0_m=0.0, y0_m=0.0, spacing_m=1.0)
    bare = SimpleNamespace(name="bare", surface=SimpleNamespace(kernel=dem.kernel, fparams=dem.fparams,
                                                                table=dem.table), grid=valley.to_grid())
    with pytest.raises(InputError, match="does not know"):
        PointMassModel(bare, {}, Numerics())
