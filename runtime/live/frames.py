"""The loop's side of the live view: a publisher the loop calls with each recorded row.

The loop never waits on the page. `Publisher.__call__` (ControlLoop.observer) appends a reference
to the row into a bounded ring every `every` periods and notes the periods where the state changed;
that is all it does in the loop's thread. The server's threads read the ring and encode what they
send; a frame the ring dropped before a page read it is a dropped frame, never a dropped period.
Under pacing (simulated trials), the publisher sleeps when the trial runs ahead of the wall clock.
"""

from __future__ import annotations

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
_INTENT, _STATE = COLUMNS.index("intent"), COLUMNS.index("state")


def frame_of(row, states) -> list:
    """A recorded row (COLUMNS) as a frame (FRAME_FIELDS), JSON-ready: non-finite numbers are None."""
    out = [row[_T], row[_X], row[_Y], row[_YAW]]
    out += [math.hypot(row[i], row[i + 1]) for i in _PAIRS]
    out = [v if math.isfinite(v) else None for v in out]
    state = int(row[_STATE])
    return out + [goal_name(int(row[_INTENT])), states[state] if 0 <= state < len(states) else None]


class Publisher:
    """One trial's frames. Call it as the loop's observer; read it from any other thread.

    `control_rate`: the loop's (Hz), to publish at FRAME_RATE; `pace`: simulated seconds per
    wall-clock second (1: real time; 0: as fast as the loop runs, never waiting)."""

    def __init__(self, control_rate: float = 500.0, pace: float = 0.0):
        self.every = max(1, round(control_rate / FRAME_RATE))
        self.pace = pace
        self.ring: deque = deque(maxlen=int(RING_SECONDS * FRAME_RATE))  # (seq, row)
        self.seq = 0  # frames published so far; the next frame's number
        self.periods = 0  # rows seen (periods, when every period is recorded)
        self.changes: list = []  # (t, state index) where the state changed, the first row's included
        self.states: list = []  # the recorder's state names (its list, read as it grows)
        self.outcome: dict | None = None  # set once, when the trial ends (`finish`)
        self.ended = threading.Event()
        self._state = None
        self._wall0 = None
        self._latest = None

    def __call__(self, row, recorder) -> None:
        n = self.periods
        self.periods = n + 1
        state = row[_STATE]
        if state != self._state:  # states change only on HLC ticks: a compare per period
            self._state = state
            self.states = recorder.states
            self.changes.append((row[_T], state))
        self._latest = row
        if n % self.every:
            return
        self.ring.append((self.seq, row))  # a reference: the server encodes it, not the loop
        self.seq += 1
        if self.pace > 0:
            self._wait(row[_T])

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
        latest = self._latest
        if latest is not None and (not self.ring or self.ring[-1][1] is not latest):
            self.ring.append((self.seq, latest))  # the last period, whatever the frame rate skipped
            self.seq += 1
        self.outcome = outcome
        self.ended.set()

    # ---- read from the server's threads ----
    def frames_after(self, seq: int) -> tuple[list, int, int]:
        """(frames numbered `seq` and on, still in the ring, the next seq to ask for, frames dropped:
        those numbered `seq` and on that the ring no longer holds)."""
        held = list(self.ring)  # one C-level copy: safe against the loop's appends
        states = self.states
        if not held or held[-1][0] < seq:
            return [], max(seq, self.seq if not held else held[-1][0] + 1), 0
        first = held[0][0]
        start = max(0, seq - first)
        frames = [frame_of(row, states) for _, row in held[start:]]
        return frames, held[-1][0] + 1, max(0, first - seq)

    def transitions(self) -> list:
        """(t, state name) of every state change so far."""
        states = self.states
        return [(t, states[s] if 0 <= s < len(states) else None) for t, s in list(self.changes)]

    def snapshot(self) -> dict:
        """What /state answers: the trial time, the state, the latest signals by name, the outcome."""
        row = self._latest
        states = self.states
        signals = None if row is None else dict(zip(COLUMNS, row))
        if signals is not None:
            signals = {k: (v if not isinstance(v, float) or math.isfinite(v) else None) for k, v in signals.items()}
            signals["intent"] = goal_name(int(row[_INTENT]))
            signals["state"] = states[int(row[_STATE])] if 0 <= int(row[_STATE]) < len(states) else None
        state = signals["state"] if signals else None
        return {"t": row[_T] if row is not None else 0.0, "state": state, "active": active_states(state),
                "signals": signals, "periods": self.periods, "frames": self.seq, "outcome": self.outcome}


def active_states(leaf: str | None) -> list[str]:
    """The active state's path and every compound around it, outermost first."""
    if not leaf:
        return []
    parts = leaf.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts) + 1)]
