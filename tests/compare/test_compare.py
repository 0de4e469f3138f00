"""``runout compare``: the point mass and the MPS flow from the same release on the same grid."""

import math

import numpy as np
import pytest
from cmp_scenes import small_scene, write_plane_dem

from runout.cli.main import main
from runout.compare.study import COLUMNS, equivalent_drag
from runout.errors import InputError
from runout.io.table import read_csv
from runout.scene.load import validate


def test_equivalent_drag_of_a_film():
    """b = 1/(rho h (1/beta + h/(3 mu))): the steady film's depth-mean speed is g sin(theta)/b."""
    rho, h, mu, beta, theta = 300.0, 1.0, 5000.0, 200.0, math.radians(30.0)
    b = equivalent_drag(rho, h, mu, beta)
    g_t = rho * 9.81 * math.sin(theta)              # basal shear stress per unit thickness
    mean_speed = g_t * h / beta + g_t * h ** 2 / (3 * mu)   # slip + Newtonian film (mean of G(hy - y^2/2)/mu)
    assert 9.81 * math.sin(theta) / b == pytest.approx(mean_speed, rel=1e-12)
    assert equivalent_drag(rho, h, mu, None) == pytest.approx(3 * mu / (rho * h ** 2))


@pytest.fixture(scope="module")
def dem(tmp_path_factory):
    return write_plane_dem(tmp_path_factory.mktemp("dem") / "plane.tif")


@pytest.fixture(scope="module")
def compared(dem, tmp_path_factory):
    from runout.run import run_scene

    out = tmp_path_factory.mktemp("compare")
    summary, _ = run_scene(small_scene(dem), out_dir=out, progress=False)
    return summary, out


def test_both_advance_and_the_columns_are_consistent(compared):
    """Both move down the slope from the same start; every difference column is the difference of its
    columns; the point mass starts at the release centroid, where the MPS centroid starts (within l0)."""
    summary, out = compared
    header, rows = read_csv(out / "compare.csv")
    assert header == list(COLUMNS)
    c = {name: np.array([float(r[i]) for r in rows]) for i, name in enumerate(header)}
    assert c["t_s"][0] == 0.0 and c["t_s"][-1] == pytest.approx(2.5)
    assert len(rows) == summary["samples"] >= 10
    for key in ("pm_runout_m", "mps_centroid_runout_m", "mps_front_station_m"):
        assert np.all(np.diff(c[key]) > 0), key       # both advance at every sample
    assert c["pm_runout_m"][-1] > 5.0 and c["mps_centroid_runout_m"][-1] > 5.0
    assert np.allclose(c["diff_station_m"], c["pm_station_m"] - c["mps_centroid_station_m"], atol=1e-12)
    assert np.allclose(c["diff_speed_mps"], c["pm_speed_mps"] - c["mps_centroid_speed_mps"], atol=1e-12)
    assert np.allclose(c["diff_runout_m"], c["pm_runout_m"] - c["mps_centroid_runout_m"], atol=1e-12)
    assert np.allclose(c["diff_front_m"], c["pm_front_station_m"] - c["mps_front_station_m"], atol=1e-12)
    assert np.allclose(c["pm_runout_m"], c["pm_station_m"] - c["pm_station_m"][0])
    assert abs(c["mps_centroid_station_m"][0]) < 0.5       # l0: the seeded centroid is the release centroid
    assert summary["differences"]["final_runout_m"] == pytest.approx(c["diff_runout_m"][-1])
    assert (out / "compare.png").is_file() and (out / "compare_terrain.png").is_file()


def test_start_from_rest_agrees_with_the_shared_acceleration(compared):
    """From rest both accelerate at g sin(theta) minus the same basal drag: at t = 0.5 s (before the MPS
    body deforms much) the speeds agree within 10 % and the point mass follows dV/dt = g sin(theta) - b V."""
    summary, out = compared
    header, rows = read_csv(out / "compare.csv")
    c = {name: np.array([float(r[i]) for r in rows]) for i, name in enumerate(header)}
    k = int(np.argmin(np.abs(c["t_s"] - 0.5)))
    t = c["t_s"][k]
    b = summary["equivalent_drag"]["b_per_unit_mass_per_s"]
    v_pm = 9.81 * 0.5 / b * (1.0 - math.exp(-b * t))
    assert c["pm_speed_mps"][k] == pytest.approx(v_pm, rel=1e-3)
    assert c["mps_centroid_speed_mps"][k] == pytest.approx(c["pm_speed_mps"][k], rel=0.1)
    assert summary["pointmass"]["effects"] == ["friction", "viscous_drag", "turbulent_drag"]
    assert summary["equivalent_drag"]["thickness_m"] == pytest.approx(1.0, abs=0.26)   # 2 layers of 0.5 m


@pytest.mark.parametrize("values, fragments", [
    ({"mps.case.bogus": 1}, ("'mps.case.bogus'", "unknown key")),
    ({"mps.effects.gravitation": {}}, ("'mps.effects.gravitation'", "unknown effect")),
    ({"pointmass.effects.friction": {"mu": -1.0}}, ("'pointmass.effects.friction.mu'",)),
    ({"effects.friction": {"mu": 0.2}}, ("'effects.friction'", "[pointmass.effects.*]")),
    ({"pointmass.effects.viscous_drag": {"b_per_unit_mass_per_s": 0.5}}, ("'pointmass.effects.viscous_drag'",)),
    ({"mps.case.xmax_m": -5.0}, ("'mps.case.xmax_m'",)),
    ({"compare.pointmass_drag": "guess"}, ("'compare.pointmass_drag'",)),
])
def test_bad_compare_scenes_are_one_line_errors(dem, values, fragments):
    with pytest.raises(InputError) as info:
        small_scene(dem, **values)
    message = str(info.value)
    assert "\n" not in message
    for fragment in fragments:
        assert fragment in message, message


def test_equivalence_needs_a_newtonian_fluid_and_the_cli_exits_2(dem, tmp_path, capsys):
    raw = small_scene(dem).raw
    raw["mps"]["fluid"] = {}
    raw["mps"]["effects"]["bingham"] = {"yield_stress_pa": 100.0, "plastic_viscosity_pa_s": 50.0}
    with pytest.raises(InputError, match="'compare.pointmass_drag': 'equivalent' needs a Newtonian"):
        validate(raw, source="c.toml")
    assert main(["compare", "valley"]) == 2
    assert "runs compare scenes" in capsys.readouterr().err
    assert main(["compare", str(tmp_path / "none.toml")]) == 2
    assert main(["compare", "--set", "mps.numerics.l0_m=-1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "'mps.numerics.l0_m'" in err[-1]
