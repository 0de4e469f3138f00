"""Feedback: the tqdm progress bar behind the Progress interface, drawn only on a terminal."""

import io

from runout.progress import Progress, status


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_draws_on_a_terminal_and_ends_complete():
    stream = Terminal()
    with Progress(4.0, "mps", stream=stream) as bar:
        for _ in range(4):
            bar.advance(1.0)
    text = stream.getvalue()
    assert bar.enabled and bar.done == 4.0
    assert "mps" in text and "100.0%" in text and "4/4" in text and text.endswith("\n")


def test_progress_is_silent_off_a_terminal_or_when_disabled():
    quiet, off = io.StringIO(), Terminal()
    with Progress(3, "x", stream=quiet) as a:
        a.update(10)                       # clipped to the total
    with Progress(3, "x", stream=off, enabled=False) as b:
        b.advance()
    assert not a.enabled and a.done == 3.0 and quiet.getvalue() == ""
    assert not b.enabled and off.getvalue() == ""


def test_status_lines_only_on_a_terminal():
    term, pipe = Terminal(), io.StringIO()
    status("compiling kernels (first run only)", stream=term)
    status("compiling kernels (first run only)", stream=pipe)
    assert term.getvalue() == "compiling kernels (first run only)\n" and pipe.getvalue() == ""


def test_a_scene_error_comes_before_the_heavy_imports():
    """Validating a point-mass scene (and refusing a bad value) must not import landlab, which took 2-8 s
    of the 12-20 s a user waited for a one-line scene error."""
    import subprocess
    import sys

    code = ("import sys\n"
            "from runout.cli.main import main\n"
            "assert main(['simulate', 'valley', '--set', 'terrain.slope_deg=99']) == 2\n"
            "print(sorted(m for m in ('landlab', 'matplotlib', 'rasterio', 'pyvista') if m in sys.modules))\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert "'terrain.slope_deg'" in result.stderr
    assert result.stdout.strip() == "[]"
