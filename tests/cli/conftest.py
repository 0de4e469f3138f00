"""Helpers of the command-line tests: run ``runout`` in-process and check a refusal."""

import pytest

from runout.cli.main import main


@pytest.fixture
def cli(capsys, monkeypatch, tmp_path):
    """``cli(*args) -> (code, stdout, stderr)``: the command line run in-process inside ``tmp_path``."""
    monkeypatch.chdir(tmp_path)

    def run(*args):
        code = main([str(a) for a in args])
        out, err = capsys.readouterr()
        return code, out, err

    return run

