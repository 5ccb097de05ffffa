"""A one-line progress bar on stderr: done, failed, elapsed and the time left.

It shows as soon as the trials start (`begin`), so a long study says at once that it runs. On a
terminal the line is rewritten in place, at most `every_tty` seconds apart; in a log it is a line
per tenth of the trials, or `every_log` seconds after the last line if that comes first.
"""

from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, total: int, label: str, stream=None, enabled: bool = True, clock=time.monotonic,
                 every_log: float = 30.0, every_tty: float = 0.1):
        self.total = total
        self.label = label
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.clock = clock
        self.every_log, self.every_tty = every_log, every_tty
        self.start = clock()
        self.done = 0
        self.failed = 0
        self._tty = getattr(self.stream, "isatty", lambda: False)()
        self._last_decile = -1
        self._last_shown = -float("inf")  # clock time of the last line written

    def line(self) -> str:
        width = 24
        filled = int(width * self.done / self.total) if self.total else width
        elapsed = self.clock() - self.start
        left = elapsed / self._ran * (self.total - self.done) if self._ran else float("nan")
        left_text = f"{left:.0f} s left" if self._ran else "estimating"
        return (f"{self.label} [{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} "
                f"failed {self.failed}  {elapsed:.0f} s, {left_text}")

    @property
    def _ran(self) -> int:
        """Trials finished since `begin` (those done before it, in an earlier run, took no time here)."""
        return self.done - self._before

    _before = 0

    def begin(self) -> None:
        """The trials start now; `done` holds those finished before (a resumed study's)."""
        self.start = self.clock()
        self._before = self.done
        self._show(force=True)

    def advance(self, failed: bool = False) -> None:
        self.done += 1
        self.failed += int(failed)
        self._show()

    def _show(self, force: bool = False) -> None:
        if not self.enabled:
            return
        now = self.clock()
        if self._tty:
            if force or self.done == self.total or now - self._last_shown >= self.every_tty:
                self._write("\r" + self.line(), now)
            return
        decile = int(10 * self.done / self.total) if self.total else 10
        if force or decile != self._last_decile or now - self._last_shown >= self.every_log:
            self._last_decile = decile
            self._write(self.line() + "\n", now)

    def _write(self, text: str, now: float) -> None:
        self._last_shown = now
        self.stream.write(text)
        self.stream.flush()

    def close(self) -> None:
        if self.enabled and self._tty:
            self.stream.write("\n")
            self.stream.flush()
