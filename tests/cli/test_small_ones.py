"""Small things a first user meets: the default scene ends inside the grid; compare's figure keeps
one unit per axis."""

import re

import numpy as np

from runout.cli.commands import simulate


def test_the_default_scene_shows_a_complete_runout():
    from runout.scene.load import load_scene

    scene = load_scene(None, default=simulate.DEFAULT_SCENE)
    assert scene.source == "embedded:valley_runout" and scene.terrain.runout_length_m > 0


def test_compare_figure_has_one_unit_per_axis():
    from runout.compare.figure import series_figure
    from runout.compare.study import COLUMNS

    t = np.linspace(0.0, 10.0, 11)
    table = np.column_stack([t] + [np.sin(t + k) for k in range(len(COLUMNS) - 1)])
    fig = series_figure(table, COLUMNS, "test")
    for ax in fig.axes:
        units = set(re.findall(r"\((m/s|m)\)", ax.get_ylabel()))
        assert len(units) == 1, ax.get_ylabel()
        for line in ax.get_lines():
            label = line.get_label()
            if "speed" in label and not label.startswith("_"):
                assert units == {"m/s"}, (ax.get_ylabel(), label)
            elif not label.startswith("_"):
                assert units == {"m"} or "speed" in label, (ax.get_ylabel(), label)


def test_glide_runs_the_papers_six_runs_by_default_and_the_variants_on_request():
    import argparse

    from runout.cli.commands import glide

    parser = argparse.ArgumentParser()
    glide.configure(parser)
    default = glide._options(parser.parse_args([]))
    assert default.sensitivity is False and default.mu_values == (250.0, 500.0, 750.0, 1000.0, 1250.0, 1500.0)
    assert glide._options(parser.parse_args(["--sensitivity"])).sensitivity is True
