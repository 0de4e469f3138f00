"""The peer-benchmark package without the peer binaries: registry, 'not installed' reasons, MPS-Basic's
set-up files and the parsing of its output."""

from types import SimpleNamespace

import pytest

from runout import peers
from runout.peers import bench, mpsbasic

SAMPLE_STDOUT = """Setting file: settings.yml
*** START SIMULATION ***
1: dt=0.001s   t=0.001s   fin=0.0s   elapsed=0h 00m 00s   remain=0h 00m 00s   ave=0.002s/step   last=0.002s/step   out=1files   Courant=0.01
2: dt=0.001s   t=0.002s   fin=0.0s   elapsed=0h 00m 00s   remain=0h 00m 00s   ave=0.003s/step   last=0.004s/step   out=1files   Courant=0.02

Total Simulation time = 0h 00m 00s
*** END SIMULATION ***
"""


def test_registry_names_the_three_peers_and_a_missing_module_is_not_built_in(monkeypatch):
    assert set(peers.PEERS) == {"mpsbasic", "lammps", "avaframe"}
    assert peers.load("mpsbasic") is mpsbasic
    monkeypatch.setitem(peers.PEERS, "nopeer", "runout.peers.nopeer_absent")
    reason = peers.load("nopeer")
    assert isinstance(reason, str) and reason.startswith("not built in")


def test_bench_reports_a_missing_module_and_goes_on(monkeypatch, capsys):
    monkeypatch.setitem(peers.PEERS, "nopeer", "runout.peers.nopeer_absent")
    figures = bench.run_peer("nopeer", SimpleNamespace(quick=True))
    assert figures["rows"] == [] and figures["status"].startswith("not built in")
    assert "nopeer: not built in" in capsys.readouterr().out


def test_mpsbasic_not_installed_reasons(monkeypatch, tmp_path):
    monkeypatch.delenv(mpsbasic.ENV, raising=False)
    assert "not installed" in mpsbasic.available(SimpleNamespace(mpsbasic=None))
    missing = str(tmp_path / "mps")
    assert missing in mpsbasic.available(SimpleNamespace(mpsbasic=missing))
    monkeypatch.setenv(mpsbasic.ENV, missing)
    assert missing in mpsbasic.available(SimpleNamespace())
    exe = tmp_path / "mps_exe"
    exe.write_text("#!/bin/sh\n")
    exe.chmod(0o755)
    assert mpsbasic.available(SimpleNamespace(mpsbasic=str(exe))) is None


def test_dam_break_set_up_has_mps_basic_stock_counts(tmp_path):
    # MPS-Basic's stock input/dambreak/input.prof: 627 particles = 231 fluid + 202 wall + 194 dummy
    counts = mpsbasic.write_prof(tmp_path / "input.prof", mpsbasic.L0_STOCK)
    assert counts == {"fluid": 231, "wall": 202, "dummy": 194, "total": 627}
    lines = (tmp_path / "input.prof").read_text().splitlines()
    assert lines[:3] == ["0", "627", "3 -0.1 -0.1 0 0 0 0"]
    # 2x finer: 1609 = 861 + 378 + 370 (the generator's counts at l0 = 0.0125)
    assert mpsbasic.write_prof(tmp_path / "k2.prof", mpsbasic.L0_STOCK / 2)["total"] == 1609
    mpsbasic.write_settings(tmp_path / "settings.yml", 0.0125, 5e-4, 40)
    text = (tmp_path / "settings.yml").read_text()
    assert "particleDistance: 0.0125\n" in text and "dt: 0.0005\n" in text
    assert "endTime: 0.01975\n" in text  # (40 - 0.5) dt: exactly 40 steps of t += dt


def test_three_dimensional_dam_break_closes_the_tank_across_its_depth(tmp_path):
    counts = mpsbasic.write_prof(tmp_path / "input.prof", mpsbasic.L0_STOCK, 0.25)
    assert counts["fluid"] == 11 * 21 * 11  # the 2-D column's lattice points on 11 planes across the depth
    # walls and dummies: the 2-D ones on every plane across the tank, plus the two side walls
    assert counts["wall"] + counts["dummy"] == counts["total"] - counts["fluid"] > 15 * (627 - 231)
    z = [float(line.split()[3]) for line in (tmp_path / "input.prof").read_text().splitlines()[2:]]
    assert min(z) == pytest.approx(-0.1) and max(z) == pytest.approx(0.35)
    mpsbasic.write_settings(tmp_path / "settings.yml", 0.025, 1e-3, 10, depth=0.25)
    text = (tmp_path / "settings.yml").read_text()
    assert text.startswith("dim: 3\n") and "domainMax: [1.1, 2.0, 0.35]" in text


def test_parse_output_takes_the_last_step_line():
    figures = mpsbasic.parse_output(SAMPLE_STDOUT)
    assert figures["steps"] == 2 and figures["t_s"] == pytest.approx(0.002)
    assert figures["loop_wall_s"] == pytest.approx(0.006)
    with pytest.raises(ValueError):
        mpsbasic.parse_output("no steps here\n")


def test_format_row_prints_ratio_and_note():
    line = bench.format_row({"case": "c", "setup": "s", "threads": 2, "runout": 1.0, "peer": 3.0, "ratio": 3.0,
                             "unit": "ms/step", "load": 1.5, "note": "pressure 50 %"})
    assert "3.00x" in line and "pressure 50 %" in line and "load 1.50" in line


def test_a_failing_peer_is_reported_and_the_bench_goes_on(monkeypatch, capsys):
    def fail(options):
        raise RuntimeError("MPS-Basic exited with 1 at k = 2: boom")

    monkeypatch.setattr(mpsbasic, "available", lambda options: None)
    monkeypatch.setattr(mpsbasic, "side_by_side", fail)
    figures = bench.run_peer("mpsbasic", SimpleNamespace(quick=True))
    assert figures["rows"] == [] and figures["status"] == "failed: MPS-Basic exited with 1 at k = 2: boom"
    assert "the peer's run failed: MPS-Basic exited with 1" in capsys.readouterr().out
