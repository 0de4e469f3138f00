"""Ordered stages of a time step and the runner that runs, counts and times them.

Both particle methods build their step as a list of stages from the effects a scene lists; an effect
that is absent contributes no stage, so its kernels are never called, and the runner's counters prove
it (per stage, and per scene effect a stage serves). :mod:`mps.fluid` sorts its stages by a fixed
algorithm order and runs slices of the list (``run(sim, dt, first, stop)``); :mod:`mps.granular` runs
bound methods of its solver (:class:`FunctionStage`) in the order it builds them.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence


class Stage:
    """A named piece of the step.

    Attributes
    ----------
    name : str
        Unique within a step.
    effects : tuple of str
        Scene effects this stage evaluates (empty for bookkeeping stages).
    """

    name = "stage"
    effects: tuple[str, ...] = ()

    def run(self, *args) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def reset(self) -> None:
        """Forget anything carried between steps that is not state (called at checkpoint steps)."""


class FunctionStage(Stage):
    """A stage that calls ``function()`` (the arguments of :meth:`StageRunner.run` are not passed).

    Parameters
    ----------
    name : str
    function : callable
        Called with no arguments.
    effects : sequence of str
        Scene effects it evaluates.
    """

    def __init__(self, name: str, function: Callable[[], object], effects: Sequence[str] = ()):
        self.name = name
        self.function = function
        self.effects = tuple(effects)

    def run(self, *args) -> None:
        self.function()


class StageRunner:
    """Runs stages in order and keeps per-stage call counts and wall times.

    Parameters
    ----------
    stages : sequence of Stage
    order : sequence of str, optional
        Every allowed stage name in the order of the algorithm; the stages are sorted by it and a name
        outside it is an error. Without it the stages run in the order given.
    """

    def __init__(self, stages: Sequence[Stage], order: Sequence[str] | None = None):
        stages = list(stages)
        if order is not None:
            unknown = [s.name for s in stages if s.name not in order]
            if unknown:
                raise ValueError(f"unknown stages {unknown}")
            stages.sort(key=lambda s: order.index(s.name))
        names = [s.name for s in stages]
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate stages in {names}")
        self.order = tuple(order) if order is not None else tuple(names)
        self.stages = stages
        self.calls = {s.name: 0 for s in stages}
        self.seconds = {s.name: 0.0 for s in stages}

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.stages)

    def get(self, name: str) -> Stage | None:
        for s in self.stages:
            if s.name == name:
                return s
        return None

    def index(self, name: str) -> int:
        """Position of the first stage that runs at or after ``name`` in the order."""
        rank = self.order.index(name)
        for k, s in enumerate(self.stages):
            if self.order.index(s.name) >= rank:
                return k
        return len(self.stages)

    def run(self, *args, first: int = 0, stop: int | None = None) -> None:
        """Run the stages ``first:stop`` (all by default) in order, passing ``args`` to each."""
        for stage in self.stages[first:stop]:
            start = time.perf_counter()
            stage.run(*args)
            self.seconds[stage.name] += time.perf_counter() - start
            self.calls[stage.name] += 1

    def reset(self) -> None:
        for stage in self.stages:
            stage.reset()

    def effect_calls(self) -> dict[str, int]:
        """Steps in which each effect was evaluated: the most calls of a stage serving it (absent
        effects do not appear, i.e. 0 calls)."""
        counts: dict[str, int] = {}
        for s in self.stages:
            for e in s.effects:
                counts[e] = max(counts.get(e, 0), self.calls[s.name])
        return counts

    def set_calls(self, calls: dict[str, int]) -> None:
        """Restore the call counters (a resumed run continues them)."""
        for name in self.calls:
            self.calls[name] = int(calls.get(name, 0))
