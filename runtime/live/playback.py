"""A recording as the live page's source: every frame at once, for the page's own player (play,
pause, seek, speed), and the state changes and the outcome the recording holds."""

from __future__ import annotations

import json
import math

import numpy as np

from .frames import FRAME_FIELDS, FRAME_RATE, active_states

_FORCES = ("FH", "FR", "Fstr", "Fact", "Fref")


class RecordingSource:
    def __init__(self, recording):
        table = recording.table()
        t = np.asarray(table["t_s"], dtype=float)
        # One frame per 1 / FRAME_RATE s of the loop's clock, as a live trial publishes them, and the last period.
        step = max(1, int(round(1.0 / (FRAME_RATE * float(np.median(np.diff(t)))))) if len(t) > 1 else 1)
        keep = list(range(0, len(t), step))
        if keep and keep[-1] != len(t) - 1:
            keep.append(len(t) - 1)
        magnitude = {name: np.hypot(np.asarray(table[f"{name}_x_N"]), np.asarray(table[f"{name}_y_N"]))
                     for name in _FORCES}
        columns = [t, table["x_m"], table["y_m"], table["yaw_rad"], *(magnitude[n] for n in _FORCES)]
        columns = [np.asarray(c, dtype=float) for c in columns]
        self.frames = [[_finite(c[i]) for c in columns] + [table["intent"][i], table["state"][i]] for i in keep]
        states = table["state"]
        self.changes = [(float(t[i]), states[i]) for i in range(len(states)) if i == 0 or states[i] != states[i - 1]]
        summary = recording.metadata.get("outcome", {}).get("summary")
        self.outcome = json.loads(summary) if summary else None
        self.periods = len(t)

    def transitions(self) -> list:
        return self.changes

    def everything(self) -> dict:
        return {"frames": self.frames, "changes": self.changes, "outcome": self.outcome}

    def snapshot(self) -> dict:
        """The recording's last period, as /state gives a live trial's latest."""
        last = self.frames[-1] if self.frames else None
        state = last[-1] if last else None
        return {"t": last[0] if last else 0.0, "state": state, "active": active_states(state),
                "signals": None if last is None else dict(zip(FRAME_FIELDS, last)),
                "periods": self.periods, "frames": len(self.frames), "outcome": self.outcome}


def _finite(value) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None
