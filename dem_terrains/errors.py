"""Error types shared by every package of the project.

Bad input must produce one clear line that names the file, key or value and what is allowed; the CLI
turns :class:`InputError` into that line and exit code 2. It lives in the base layer and has no
dependencies, so that every package (``dem_terrains``, ``mps``, ``runout``) can raise it;
:mod:`runout.errors` re-exports the same classes.
"""

from __future__ import annotations


class InputError(ValueError):
    """Invalid user input (scene, file, option); the message is a single line.

    Parameters
    ----------
    message : str
        What is wrong and what is allowed. Newlines are folded into spaces so that the
        message stays on one line whatever the caller passed.
    """

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).split()))


class SimulationError(RuntimeError):
    """A run could not continue (for example a solver that failed to converge)."""
