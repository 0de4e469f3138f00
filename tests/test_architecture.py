"""The architecture contracts of pyproject.toml hold: layers run one way and no package has an import cycle.

``lint-imports`` reads ``[tool.importlinter]`` from pyproject.toml (contracts: the package layers
runout > mps > dem_terrains, mps.fluid independent of mps.granular, the layers inside runout, no cycles
between the siblings of any package). A back arrow anywhere fails this test.
"""

import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _lint_imports() -> subprocess.CompletedProcess:
    exe = shutil.which("lint-imports") or str(Path(sys.executable).with_name("lint-imports"))
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([exe, "--config", str(ROOT / "pyproject.toml"), "--no-cache"], cwd=ROOT, env=env,
                          capture_output=True, text=True)


def test_import_contracts_are_kept():
    result = _lint_imports()
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-2000:]
    contracts = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"]
    assert f"Contracts: {len(contracts)} kept, 0 broken." in result.stdout


def test_a_back_arrow_breaks_the_contracts(tmp_path):
    """The check can fail: a copy of the base layer that imports the application is refused."""
    for package in ("dem_terrains", "mps", "runout"):
        shutil.copytree(ROOT / package, tmp_path / package, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    (tmp_path / "dem_terrains" / "back_arrow.py").write_text("import runout.models\n")
    exe = shutil.which("lint-imports") or str(Path(sys.executable).with_name("lint-imports"))
    result = subprocess.run([exe, "--config", str(tmp_path / "pyproject.toml"), "--no-cache"], cwd=tmp_path,
                            env=dict(os.environ, PYTHONPATH=str(tmp_path)), capture_output=True, text=True)
    assert result.returncode == 1
    assert "dem_terrains.back_arrow -> runout.models" in result.stdout
