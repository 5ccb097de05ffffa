"""The safety supervisor: it sits between the admittance and the plant, so no behaviour can
bypass it. Non-finite or stale sensor data, or a behaviour's `abort_ramp`, trips it; once
tripped, the commanded twist is scaled down linearly to rest over `stop_time`.
"""

from __future__ import annotations

import math


class SafetySupervisor:
    def __init__(self, stop_time: float, stale_after: float):
        if not stop_time > 0:
            raise ValueError(f"abort_stop_time must be > 0 s, got {stop_time}")
        if not stale_after > 0:
            raise ValueError(f"sensor_timeout must be > 0 s, got {stale_after}")
        self.stop_time = stop_time
        self.stale_after = stale_after
        self.reason: str | None = None
        self.tripped_at: float | None = None

    @property
    def tripped(self) -> bool:
        return self.reason is not None

    def trip(self, t: float, reason: str) -> None:
        if self.reason is None:
            self.reason = reason
            self.tripped_at = t

    def sample_ok(self, t: float, sample, new_reading: bool = True) -> bool:
        """Check one plant reading; trip and return False if it must not be used.

        The wrenches are checked only when `new_reading` (the loop sees each 200 Hz reading two
        or three times; a bad one is never used, so it need not be checked again).
        """
        # One sum instead of separate checks: NaN and inf propagate through it.
        _, (px, py, pyaw), (vx, vy, wz), r, h, force_t = sample  # unpacked at once: cheaper than by name
        total = px + py + pyaw + vx + vy + wz
        if new_reading:
            total += r[0] + r[1] + r[2] + h[0] + h[1] + h[2]
        if not math.isfinite(total):
            self.trip(t, "non-finite sensor data")
            return False
        if t - force_t > self.stale_after:
            self.trip(t, f"stale force data ({t - force_t:.3f} s old)")
        return True

    def scale(self, t: float) -> float:
        """Factor applied to the commanded twist: 1 until tripped, then a ramp to 0."""
        if self.tripped_at is None:
            return 1.0
        return max(0.0, 1.0 - (t - self.tripped_at) / self.stop_time)

    def at_rest(self, t: float) -> bool:
        return self.tripped_at is not None and t - self.tripped_at >= self.stop_time
