"""The UR loop's own CPU time per cycle, apart from ur_rtde's calls: what a benchmark of the
adapter's loop measures a change by (recording, publishing to the live page)."""

from __future__ import annotations

import time


class LoopCpu:
    """The runtime loop's own CPU time per cycle on a plant (this thread's: what other processes
    take counts not): from `step`'s return to the next `step`, less the time inside `read` and
    `command` (ur_rtde's calls, which the recorder and the live page's publisher never enter): their
    work is all in this share, where the noise of ur_rtde's socket calls does not hide it."""

    def __init__(self, plant):
        self.cycles: list[float] = []
        self._read, self._command, self._step = plant.read, plant.command, plant.step
        self._since, self._inside = None, 0.0
        plant.read, plant.command, plant.step = self.read, self.command, self.step

    def read(self):
        start = time.thread_time()
        sample = self._read()
        self._inside += time.thread_time() - start
        return sample

    def command(self, twist) -> None:
        start = time.thread_time()
        self._command(twist)
        self._inside += time.thread_time() - start

    def step(self, dt: float) -> None:
        now = time.thread_time()
        if self._since is not None:
            self.cycles.append(now - self._since - self._inside)
        self._step(dt)
        self._since, self._inside = time.thread_time(), 0.0
