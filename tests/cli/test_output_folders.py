"""A run owns its output folder; resume reads the folder's scene and survives a damaged checkpoint."""

import json

import numpy as np
import pytest

from cli_helpers import one_line, tree

TERRAIN = "valley_terrain"   # the fastest embedded scene (the terrain job, no kernels)


def test_a_folder_of_another_scene_is_refused_unless_overwrite(cli, tmp_path):
    out = tmp_path / "out"
    assert cli("simulate", TERRAIN, "--out", out)[0] == 0
    (out / "frame_0099.vtu").write_text("left over from the earlier run")
    before = tree(out)
    code, _, err = cli("simulate", TERRAIN, "--out", out, "--set", "terrain.spacing_m=20.0")
    assert code == 2
    assert "holds the products of another scene" in one_line(err) and "--overwrite" in err
    assert tree(out) == before                       # nothing touched
    code, _, err = cli("simulate", TERRAIN, "--out", out, "--set", "terrain.spacing_m=20.0", "--overwrite")
    assert code == 0, err
    assert not (out / "frame_0099.vtu").exists()     # cleared first
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scene"]["terrain"]["spacing_m"] == 20.0


def test_the_same_scene_again_replaces_its_earlier_run(cli, tmp_path):
    out = tmp_path / "out"
    assert cli("simulate", TERRAIN, "--out", out)[0] == 0
    (out / "checkpoints").mkdir()
    (out / "checkpoints" / "ckpt_000000999.npz").write_bytes(b"old")
    code, _, err = cli("simulate", TERRAIN, "--out", out)
    assert code == 0 and "cleared the earlier run of this scene" in err
    assert not (out / "checkpoints").exists()


def test_a_folder_without_a_run_is_used_and_its_files_kept(cli, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    assert cli("simulate", TERRAIN, "--out", out)[0] == 0
    assert (out / "notes.txt").read_text() == "mine" and (out / "summary.json").is_file()


def test_a_run_folder_holding_an_input_is_never_cleared(cli, tmp_path):
    out = tmp_path / "out"
    assert cli("simulate", TERRAIN, "--out", out)[0] == 0
    scene = out / "mine.toml"
    scene.write_text((out / "scene.toml").read_text().replace("spacing_m = 10.0", "spacing_m = 20.0"))
    before = tree(out)
    code, _, err = cli("simulate", scene, "--out", out, "--overwrite")
    assert code == 2 and "cannot be cleared" in one_line(err)
    assert tree(out) == before


def test_summary_is_written_last(cli, tmp_path):
    out = tmp_path / "out"
    assert cli("simulate", TERRAIN, "--out", out)[0] == 0
    newest = max(out.iterdir(), key=lambda p: p.stat().st_mtime_ns)
    assert newest.name == "summary.json"


@pytest.mark.parametrize("make, fragment", [
    (lambda d: (d / "file").write_text("x") and d / "file", "is a file, not a folder"),
    (lambda d: (d / "file").write_text("x") and d / "file" / "sub", "is a file, so no folder can be made"),
])
def test_an_out_that_cannot_be_a_folder_is_refused(cli, tmp_path, make, fragment):
    out = make(tmp_path)
    before = tree(tmp_path)
    code, _, err = cli("simulate", TERRAIN, "--out", out)
    assert code == 2 and fragment in one_line(err)
    assert tree(tmp_path) == before


def test_an_out_that_is_not_writable_is_refused(cli, tmp_path, monkeypatch):
    import runout.io.outdir

    # the tests run as root, for whom every folder is writable: deny the permission check itself
    monkeypatch.setattr(runout.io.outdir.os, "access", lambda path, mode: False)
    code, _, err = cli("simulate", TERRAIN, "--out", tmp_path / "new")
    assert code == 2 and "is not writable" in one_line(err)
    assert not (tmp_path / "new").exists()


def test_resume_without_a_scene_needs_a_run_folder(cli, tmp_path):
    (tmp_path / "empty").mkdir()
    code, _, err = cli("simulate", "--resume", tmp_path / "empty")
    assert code == 2 and "no scene.toml there" in one_line(err)
    assert tree(tmp_path / "empty") == {} and not (tmp_path / "runout-output").exists()


def test_resume_of_a_point_mass_scene_is_refused(cli, tmp_path):
    (tmp_path / "run").mkdir()
    code, _, err = cli("simulate", "valley", "--resume", tmp_path / "run")
    assert code == 2 and "'pointmass' runs are not checkpointed" in one_line(err)
    assert tree(tmp_path / "run") == {}


GLIDE = ["glide_box", "--set", "numerics.l0_m=0.002", "--set", "numerics.t_end_s=60.0",
         "--set", "numerics.dt_max_s=2.0", "--set", "numerics.checkpoint_interval_steps=5",
         "--set", "output.figures=false", "--set", "numerics.frame_interval_s=10.0", "--no-progress"]


def test_resume_reads_the_folders_scene_and_skips_a_damaged_checkpoint(cli, tmp_path):
    """30 steps with checkpoints at 25 and 30; the newest cut in half (a killed copy): ``--resume DIR``
    without a scene reads DIR/scene.toml, says it falls back to step 25 and ends with the same series."""
    out = tmp_path / "glide"
    code, _, err = cli("simulate", *GLIDE, "--out", out)
    assert code == 0, err
    full = (out / "timeseries.csv").read_bytes()
    newest = sorted((out / "checkpoints").glob("ckpt_*.npz"))[-1]
    newest.write_bytes(newest.read_bytes()[: newest.stat().st_size // 2])
    code, _, err = cli("simulate", "--resume", out, "--no-progress")
    assert code == 0, err
    assert f"checkpoint {newest.name} is damaged" in err and "resuming from ckpt_000000025.npz" in err
    assert (out / "timeseries.csv").read_bytes() == full
    summary = json.loads((out / "summary.json").read_text())
    assert summary["resumed_from_step"] == 25
    assert np.isfinite(summary["wall_time_s"])


def test_every_command_that_runs_a_scene_offers_overwrite():
    """The refusal names --overwrite: simulate, hazard and compare all accept it."""
    import argparse

    from runout.cli.commands import compare, hazard, simulate

    for module in (simulate, hazard, compare):
        parser = argparse.ArgumentParser()
        module.configure(parser)
        assert parser.parse_args(["--overwrite"] if module is not hazard else ["x.toml", "--overwrite"]).overwrite
