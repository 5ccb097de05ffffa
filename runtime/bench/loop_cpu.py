"""The UR loop's own CPU time per cycle, apart from ur_rtde's calls, over a whole UR trial on the
emulator: what a benchmark of the adapter's loop measures a change by (recording, publishing to the
live page)."""

from __future__ import annotations

import threading
import time

# Each bench imports what it measures when it runs: `proactive bench` loads only the figures asked for.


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


def timed_ur_trial(config, emulator, push, prepare):
    """One UR trial on the emulator, as `run` runs it (`trial._run_alone`), the person pushing `push`
    once the plant has taken its sensor biases; `prepare(loop)` sets what the bench compares (a
    recorder, an observer). Returns (the adapter's Python work per cycle in wall time, as its own
    stats keep it, s; the loop's own CPU time per cycle, s; the result or the exception that ended it)."""
    from ..trial import _run_alone, build

    spec, layout, robot_goal, plant, loop = build(config)
    prepare(loop)
    reset, reset_done = plant.reset, threading.Event()

    def reset_then_push(start):
        sample = reset(start)
        reset_done.set()
        return sample

    def person():  # beside the loop: a control request's round trip would hold up its first command
        if reset_done.wait(30):
            emulator.control.request("set_sensor", sensor=1, wrench=push)

    plant.reset = reset_then_push
    cpu = LoopCpu(plant)
    emulator.control.request("set_sensor", sensor=1, wrench=[0.0] * 6)  # no hand on the tray at the reset
    hand = threading.Thread(target=person, daemon=True)
    hand.start()
    result = _run_alone(config, spec, layout, robot_goal, plant, loop)
    reset_done.set()
    hand.join()
    return list(plant.stats.works), cpu.cycles, result
