"""Unused code fails the build: ruff (unused imports F401, unused local variables F841) and vulture
(unused definitions, with the reviewed false positives in tests/vulture_whitelist.py) over the three
packages. The tests count as users: a function only the tests call is still alive."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("dem_terrains", "mps", "runout")
#: paths left out of the vulture scan while their findings are being cleaned up (none at present)
NOT_YET: tuple[str, ...] = ()


def _tool(name: str) -> str:
    return shutil.which(name) or str(Path(sys.executable).with_name(name))


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(list(args), cwd=ROOT, capture_output=True, text=True, env=dict(os.environ))


def test_ruff_finds_no_unused_imports_or_variables():
    result = _run(_tool("ruff"), "check", "--no-cache", "--isolated", "--select", "F401,F841", *PACKAGES)
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-2000:]


def test_vulture_finds_no_unused_code():
    result = _run(_tool("vulture"), *PACKAGES, "tests", "tests/vulture_whitelist.py", "--min-confidence", "60",
                  "--ignore-decorators", "@*.register,@register,@effect,@pytest.fixture",
                  "--exclude", ",".join(("tests/data",) + NOT_YET))
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-2000:]


def test_the_checks_can_fail(tmp_path):
    """An unused import and an unused function in a copy of a module are reported."""
    (tmp_path / "dead.py").write_text("import os\n\n\ndef never_called():\n    return 1\n")
    ruff = _run(_tool("ruff"), "check", "--no-cache", "--isolated", "--select", "F401,F841", str(tmp_path))
    vulture = _run(_tool("vulture"), str(tmp_path), "--min-confidence", "60")
    assert ruff.returncode == 1 and "F401" in ruff.stdout
    assert vulture.returncode == 3 and "never_called" in vulture.stdout
