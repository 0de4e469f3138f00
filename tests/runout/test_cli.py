"""The command line: help, scenes, exit code 2 with one line on bad input, the terrain job."""

import json
import os
import subprocess
import sys

import pytest

from runout.cli.main import main


def run_cli(*args, cwd=None):
    env = dict(os.environ)
    return subprocess.run([sys.executable, "-m", "runout", *args], capture_output=True, text=True,
                          cwd=cwd, env=env)


def test_every_subcommand_has_help(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    text = capsys.readouterr().out
    for command in ("simulate", "terrain", "scenes", "bench"):
        assert command in text
        with pytest.raises(SystemExit) as sub:
            main([command, "--help"])
        assert sub.value.code == 0


def test_scenes_list_and_show(capsys):
    assert main(["scenes"]) == 0
    assert "valley_terrain" in capsys.readouterr().out
    assert main(["scenes", "show", "valley_terrain"]) == 0
    assert 'kind = "parabolic_valley"' in capsys.readouterr().out


@pytest.mark.parametrize("args, fragment", [
    (["simulate", "nope.toml"], "scene file not found"),
    (["scenes", "show", "nope"], "no embedded scene 'nope'"),
    (["simulate", "valley_terrain", "--set", "terrain.slope_deg=99"], "'terrain.slope_deg'"),
    (["bogus"], "invalid choice"),
])
def test_bad_input_exits_2_with_one_line(args, fragment, tmp_path):
    result = run_cli(*args, cwd=tmp_path)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], result.stderr
    assert "Traceback" not in result.stderr


def test_terrain_job_writes_geotiffs_and_figure(tmp_path):
    result = run_cli("terrain", "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    out = tmp_path / "out"
    for name in ("elevation.tif", "release_depth.tif", "terrain.png", "terrain_summary.json"):
        assert (out / name).is_file(), name
    summary = json.loads((out / "terrain_summary.json").read_text())
    assert summary["shape_rows_cols"] == [31, 51]
    # 40 m x 40 m rectangle on a 10 m grid: nodes 20..60 x 130..170 by the share of their cells, 1600 m^2
    assert summary["release_area_m2"] == pytest.approx(1600.0)
