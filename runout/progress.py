"""Progress bars on standard error (tqdm), shown only when it is a terminal.

:class:`Progress` is the one interface the models and commands use (``with Progress(total, label) as bar:
bar.update(done)``); it draws with `tqdm <https://tqdm.github.io>`_ so that rates, elapsed and remaining
time, terminal width and redraw throttling are those of a well-kept library rather than our own.
:func:`status` prints a one-line note (e.g. "compiling kernels") on a terminal only.
"""

from __future__ import annotations

import sys

from tqdm import tqdm

#: how the bar reads: label, percentage, bar, done/total, elapsed<remaining
BAR_FORMAT = "{desc} {percentage:5.1f}%|{bar}| {n:.4g}/{total:.4g} [{elapsed}<{remaining}]"


def _is_terminal(stream) -> bool:
    return hasattr(stream, "isatty") and stream.isatty()


class Progress:
    """Progress over ``total`` units of work.

    Parameters
    ----------
    total : float
        Amount of work (steps, simulated seconds...).
    label : str
        Text before the bar.
    enabled : bool
        Allow drawing; drawing also requires standard error to be a terminal.
    stream : file, optional
        Where to draw (default standard error).

    Examples
    --------
    >>> with Progress(10, "steps", enabled=False) as bar:
    ...     for _ in range(10):
    ...         bar.advance(1)
    >>> bar.done
    10.0
    """

    def __init__(self, total: float, label: str = "", *, enabled: bool = True, stream=None):
        self.total = float(total) if total else 1.0
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = bool(enabled) and _is_terminal(self.stream)
        self.done = 0.0
        self._bar = (tqdm(total=self.total, desc=label, file=self.stream, bar_format=BAR_FORMAT, leave=True,
                          mininterval=0.2, dynamic_ncols=True) if self.enabled else None)

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        """Draw the final state and end the line (idempotent)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def advance(self, amount: float = 1.0) -> None:
        self.update(self.done + amount)

    def update(self, done: float) -> None:
        self.done = min(float(done), self.total)
        if self._bar is not None:
            self._bar.update(self.done - self._bar.n)


def status(message: str, *, stream=None) -> None:
    """Print ``message`` on its own line of standard error when it is a terminal (else nothing)."""
    stream = stream if stream is not None else sys.stderr
    if _is_terminal(stream):
        stream.write(message + "\n")
        stream.flush()
