"""A one-line progress bar for runs that last longer than a second."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class ProgressBar:
    """Call with (done, total); draws on ``stream`` only once ``delay`` seconds have passed,
    and only when ``stream`` is a terminal (never into a log) unless ``quiet``. ``stream``
    defaults to the ``sys.stderr`` of the moment (not of the import: it may be redirected)."""

    def __init__(self, label: str, stream: TextIO | None = None, delay: float = 1.0,
                 width: int = 30, quiet: bool = False) -> None:
        stream = sys.stderr if stream is None else stream
        self.label, self.stream, self.delay, self.width = label, stream, delay, width
        self.enabled = not quiet and _is_terminal(stream)
        self.start = time.perf_counter()
        self.last = -1.0
        self.drawn = False

    def __call__(self, done: int, total: int) -> None:
        now = time.perf_counter() - self.start
        if not self.enabled or now < self.delay or (now - self.last < 0.1 and done < total):
            return
        self.last = now
        filled = self.width * done // max(total, 1)
        self.stream.write(f"\r{self.label} [{'#' * filled}{'.' * (self.width - filled)}] "
                          f"{100 * done // max(total, 1):3d}% {now:5.1f} s")
        self.stream.flush()
        self.drawn = True

    def close(self) -> None:
        """End the bar's line (if one was drawn)."""
        if self.drawn:
            self.stream.write("\n")
            self.stream.flush()


def _is_terminal(stream: TextIO) -> bool:
    isatty = getattr(stream, "isatty", None)
    return bool(isatty is not None and isatty())
