"""The flow scene: schema, bad input (one line naming the key, exit 2), products, component."""

import json
import subprocess
import sys

import pytest
import rasterio

from runout.errors import InputError
from runout.models import get_model
from runout.scene.load import validate

BASE = {
    "model": "flow",
    "terrain": {"kind": "inclined_plane", "length_m": 300.0, "width_m": 100.0, "slope_deg": 30.0,
                "spacing_m": 5.0, "z0_m": 200.0, "runout_length_m": 100.0},
    "release": {"kind": "rectangle", "xmin_m": 20.0, "xmax_m": 50.0, "ymin_m": -15.0, "ymax_m": 15.0,
                "thickness_m": 1.0},
    "effects": {"voellmy": {"mu": 0.3, "xi_m_per_s2": 1000.0}},
    "numerics": {"t_max_s": 60.0},
}


def scene(**changes):
    d = json.loads(json.dumps(BASE))
    for key, value in changes.items():
        node = d
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        if value is None:
            node.pop(parts[-1], None)
        else:
            node[parts[-1]] = value
    return d


@pytest.mark.parametrize("changes, key", [
    ({"effects.voellmy.mu": -0.1}, "effects.voellmy.mu"),
    ({"effects.voellmy.xi_m_per_s2": 0.0}, "effects.voellmy.xi_m_per_s2"),
    ({"numerics.cfl": 1.0}, "numerics.cfl"),
    ({"release.thickness_m": -1.0}, "release.thickness_m"),
    ({"effects": {"coulomb_friction": {"mu": 0.2}, "voellmy": {"mu": 0.2, "xi_m_per_s2": 100.0}}}, "effects"),
    ({"effects": {"curvature": {}}}, "effects"),
])
def test_bad_input_is_one_line_naming_the_key(changes, key):
    with pytest.raises(InputError) as err:
        validate(scene(**changes))
    message = str(err.value)
    assert "\n" not in message and key in message


def test_release_outside_the_dem_is_an_input_error(tmp_path):
    from runout.run import run_scene

    bad = scene(**{"release.xmin_m": 1000.0, "release.xmax_m": 1010.0})
    with pytest.raises(InputError) as err:
        run_scene(validate(bad), out_dir=tmp_path, progress=False)
    assert "covers no valid node" in str(err.value) and "\n" not in str(err.value)


def test_cli_exit_code_2_on_bad_input(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('model = "flow"\n[terrain]\nkind = "flat"\n[release]\nkind = "point"\nx_m = 10.0\nthickness_m = 1.0\n'
                    'y_m = 10.0\n[effects.coulomb_friction]\nmu = -1.0\n')
    out = subprocess.run([sys.executable, "-m", "runout.cli.main", "simulate", str(path)], capture_output=True,
                         text=True)
    assert out.returncode == 2 and "effects.coulomb_friction.mu" in out.stderr


def s_terrain_transform(s):
    from runout.scene.terrain import build_terrain

    return build_terrain(s.terrain).transform


def test_simulate_writes_aligned_products(tmp_path):
    from runout.run import run_scene

    s = validate(scene())
    summary, out = run_scene(s, out_dir=tmp_path, progress=False)
    for name in ("peak_thickness", "peak_speed", "peak_pressure", "arrival_time", "deposit_thickness"):
        with rasterio.open(out / f"{name}.tif") as ds:
            assert ds.shape == (21, 81) and ds.transform == s_terrain_transform(s)
    assert (out / "mass_energy.csv").read_text().startswith("t_s,mass_kg")
    assert (out / "figure.png").stat().st_size > 1000
    data = json.loads((out / "summary.json").read_text())
    assert data["model"] == "flow" and data["active_effects"] == ["voellmy"]
    assert abs(data["mass_balance_relative_error"]) < 1e-12
    assert data["runout"]["reached"] and 0 < data["runout"]["runout_angle_deg"] < 30 + 1e-9   # the slope, round-off
    assert data["end_reason"] in ("at_rest", "kinetic_energy_below_fraction", "end_time")
    assert len(data["releases"]) == 1


def test_samosat_auto_picks_the_set_by_release_volume():
    from runout.flow.effects import samosat_set_for_volume

    assert [samosat_set_for_volume(v) for v in (24999.0, 25000.0, 59999.0, 60000.0)] == \
        ["small", "medium", "medium", "large"]


def test_component_info_and_fields():
    from dem_terrains import InclinedPlane, Terrain
    from dem_terrains.release import release_rectangle
    from runout.flow.component import AvalancheFlow

    t = Terrain.from_analytic(InclinedPlane(length_m=200, width_m=60, slope_deg=35, spacing_m=5, z0_m=150,
                                            runout_length_m=60))
    release_rectangle(t, 20, 40, -10, 10, thickness_m=1.0)
    comp = AvalancheFlow(t.grid, terrain=t, effects={"coulomb_friction": {"mu": 0.4}})
    comp.run_one_step()
    for name, info in AvalancheFlow._info.items():
        assert {"dtype", "intent", "optional", "units", "mapping", "doc"} <= set(info)
        if info["intent"] == "out":
            assert name in t.grid.at_node
    assert t.grid.at_node["avalanche__max_speed"].max() > 5.0
    assert get_model("flow").name == "flow"


def test_snapshots_hold_the_flow_at_their_times(tmp_path):
    # output.snapshot_interval_s = 10 on a 30 s run: the release at t = 0 and one snapshot per 10 s of
    # simulated time, each thickness integrating to the recorded mass at that time (1e-6 relative: the
    # GeoTIFFs are float32)
    import csv

    import numpy as np

    spec = get_model("flow")
    data = scene(**{"numerics.t_max_s": 30.0, "numerics.stop_kinetic_energy_fraction": 0.0,
                    "output.snapshot_interval_s": 10.0, "output.figures": False})
    from runout.models import RunOptions

    summary = spec.run(validate(data), RunOptions(out_dir=tmp_path))
    from runout.flow import kernels as K
    from runout.flow.scene import build

    cos = build(validate(data))[1].geo[K.G_COS].reshape(-1)
    with open(tmp_path / "snapshots" / "index.csv") as f:
        rows = list(csv.DictReader(f))
    times = [float(r["t_s"]) for r in rows]
    assert times[0] == 0.0 and len(times) == 4 == summary["snapshots"]
    assert all(10.0 * k <= t < 10.0 * k + 1.0 + 1e-9 for k, t in enumerate(times))
    with open(tmp_path / "mass_energy.csv") as f:
        series = {float(r["t_s"]): float(r["mass_kg"]) for r in csv.DictReader(f)}
    with rasterio.open(tmp_path / "deposit_thickness.tif") as ds:
        transform = ds.transform
    for row in rows[1:]:
        with rasterio.open(tmp_path / "snapshots" / row["thickness"]) as ds:
            h = ds.read(1).astype(float)
            assert ds.transform == transform and ds.units[0] == "m"
        with rasterio.open(tmp_path / "snapshots" / row["speed"]) as ds:
            assert ds.read(1).max() > 0.0 and ds.units[0] == "m/s"
        # the slope-normal thickness integrates to the recorded mass: rho sum(h / cos) dx^2
        t = float(row["t_s"])
        assert h.min() >= 0.0
        mass = 200.0 * float(np.sum(h[::-1].reshape(-1) / cos)) * 25.0
        assert abs(mass / series[t] - 1.0) < 1e-6
