"""The loop's side of the live view: a publisher the loop calls every few periods.

The loop never waits on the page. The loop calls `Publisher` (ControlLoop.observer) every `every`
periods (FRAME_RATE frames a second) with that period's row; it appends a reference to the row and
the active state's name into a bounded ring and notes where the state changed; that is all it does
in the loop's thread. The server's threads read the ring and encode what they send; a frame the ring
dropped before a page read it is a dropped frame, never a dropped period. Under pacing (simulated
trials), the publisher sleeps when the trial runs ahead of the wall clock.
"""

from __future__ import annotations

import itertools
import math
import threading
import time
from collections import deque

from ..control.recorder import COLUMNS, goal_name

FRAME_RATE = 50.0  # Hz of frames a page gets: the HLC's rate, where states change
RING_SECONDS = 120.0  # s of frames kept for a page that connects late (the longest shipped trial is 30 s)

# A frame as pages and /state read it: time, pose, the planar magnitudes of the forces (N), intent, state.
FRAME_FIELDS = ("t", "x", "y", "yaw", "F_H", "F_R", "F_str", "F_act", "F_ref", "intent", "state")

_T, _X, _Y, _YAW = (COLUMNS.index(c) for c in ("t", "x", "y", "yaw"))
_PAIRS = tuple(COLUMNS.index(c) for c in ("FH_x", "FR_x", "Fstr_x", "Fact_x", "Fref_x"))
_INTENT = COLUMNS.index("intent")
WAITING = "waiting for grasp"  # the state before the machine starts, as the recorder names it


def frame_of(row, state: str) -> list:
    """A period's row (COLUMNS) and its state as a frame (FRAME_FIELDS), JSON-ready: non-finite numbers are None."""
    out = [row[_T], row[_X], row[_Y], row[_YAW]]
    out += [math.hypot(row[i], row[i + 1]) for i in _PAIRS]
    out = [v if math.isfinite(v) else None for v in out]
    return out + [goal_name(int(row[_INTENT])), state]


class Publisher:
    """One trial's frames. The loop's observer; read it from any other thread.

    `control_rate`: the loop's (Hz), to be called at about FRAME_RATE, on every HLC tick of `hlc_rate`
    (where states change) or a divisor of them; `pace`: simulated seconds per wall-clock second (1:
    real time; 0: as fast as the loop runs, never waiting)."""

    def __init__(self, control_rate: float = 500.0, pace: float = 0.0, hlc_rate: float | None = None):
        every = max(1, round(control_rate / FRAME_RATE))
        if hlc_rate:
            every = math.gcd(every, max(1, round(control_rate / hlc_rate)))
        self.every = every  # the loop calls every this many periods
        self.rate = control_rate
        self.pace = pace
        self.ring: deque = deque(maxlen=int(RING_SECONDS * FRAME_RATE))  # (seq, row, state)
        self._count = itertools.count()  # the frames' numbers
        self.changes: list = []  # (t, state) where the state changed, the first frame's included
        self.outcome: dict | None = None  # set once, when the trial ends (`finish`)
        self.ended = threading.Event()
        self._state = None
        self._wall0 = None

    def __call__(self, row, loop) -> None:
        # The loop's thread: references kept, nothing computed or encoded (the server does that).
        machine = loop.machine
        state = WAITING if machine is None else machine.leaf
        if state != self._state:  # states change only on HLC ticks, which these calls fall on
            self._state = state
            self.changes.append((row[0], state))
        self.ring.append((next(self._count), row, state))
        if self.pace > 0:
            self._wait(row[0])

    @property
    def seq(self) -> int:
        """Frames published so far; the next frame's number."""
        last = self.ring[-1] if self.ring else None
        return 0 if last is None else last[0] + 1

    @property
    def periods(self) -> int:
        """The last period published, counted from 1 (0: none yet)."""
        last = self.ring[-1] if self.ring else None
        return 0 if last is None else round(last[1][_T] * self.rate) + 1

    def _wait(self, t: float) -> None:
        """Sleep while simulated time `t` is ahead of the wall clock (scaled by the pace)."""
        now = time.perf_counter()
        if self._wall0 is None:
            self._wall0 = now - t / self.pace
        ahead = self._wall0 + t / self.pace - now
        if ahead > 0.001:
            time.sleep(ahead)

    def finish(self, outcome: dict) -> None:
        """The trial ended: `outcome` (what the page shows) goes to every page, after the last frame."""
        self.outcome = outcome
        self.ended.set()

    # ---- read from the server's threads ----
    def frames_after(self, seq: int) -> tuple[list, int, int]:
        """(frames numbered `seq` and on, still in the ring, the next seq to ask for, frames dropped:
        those numbered `seq` and on that the ring no longer holds)."""
        held = list(self.ring)  # one C-level copy: safe against the loop's appends
        if not held or held[-1][0] < seq:
            return [], seq, 0
        first = held[0][0]
        frames = [frame_of(row, state) for _, row, state in held[max(0, seq - first):]]
        return frames, held[-1][0] + 1, max(0, first - seq)

    def transitions(self) -> list:
        """(t, state name) of every state change so far."""
        return list(self.changes)

    def snapshot(self) -> dict:
        """What /state answers: the trial time, the active states, the latest signals by name, the outcome."""
        latest = self.ring[-1] if self.ring else None
        if latest is None:
            return {"t": 0.0, "state": None, "active": [], "signals": None, "periods": 0, "frames": 0,
                    "outcome": self.outcome}
        _, row, state = latest
        signals = {k: (v if not isinstance(v, float) or math.isfinite(v) else None) for k, v in zip(COLUMNS, row)}
        signals["intent"], signals["state"] = goal_name(int(row[_INTENT])), state
        return {"t": row[_T], "state": state, "active": active_states(state), "signals": signals,
                "periods": self.periods, "frames": self.seq, "outcome": self.outcome}


def active_states(leaf: str | None) -> list[str]:
    """The active state's path and every compound around it, outermost first."""
    if not leaf:
        return []
    parts = leaf.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts) + 1)]
