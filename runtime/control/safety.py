"""The safety supervisor: it sits between the admittance and the plant, so no behaviour can
bypass it. Non-finite or stale sensor data, or a behaviour's `abort_ramp`, trips it; once
tripped, the commanded twist is scaled down linearly to rest over `stop_time`.
"""

from __future__ import annotations

from proactive_hri.plant.kernel import FLOATS, driver, law

from .errors import ParameterError


@law
def finite_sample(pose, twist, robot, human, new_reading, ops):
    """Whether a plant reading may be used: one sum of its numbers (NaN and inf propagate through
    it), the wrenches only in a new reading (the loop sees each 200 Hz reading two or three times;
    a bad one is never used, so it need not be checked again)."""
    total = pose[0] + pose[1] + pose[2] + twist[0] + twist[1] + twist[2]
    if new_reading is False:  # one trial's held reading: its wrenches were checked when it was new
        return ops.isfinite(total)
    with_wrenches = total + (robot[0] + robot[1] + robot[2] + human[0] + human[1] + human[2])
    return ops.isfinite(ops.where(new_reading, with_wrenches, total))


@law
def stale(t, force_t, stale_after):
    """Whether the last force reading is too old to use."""
    return t - force_t > stale_after


@law
def ramp(t, tripped_at, stop_time, ops):
    """The abort ramp's factor on the commanded twist: from 1 when tripped down to 0 over `stop_time`."""
    left = 1.0 - (t - tripped_at) / stop_time
    return ops.positive(left)


def at_rest(t, tripped_at, stop_time):
    """Whether the abort ramp has come to rest (never before a trip: NaN or no time compares false)."""
    return t - tripped_at >= stop_time


NON_FINITE = "non-finite sensor data"  # the reason a sample that is not finite trips the supervisor


def stale_reason(t: float, force_t: float) -> str:
    """The reason a force reading too old at `t` trips the supervisor."""
    return f"stale force data ({t - force_t:.3f} s old)"


class SafetySupervisor:
    def __init__(self, stop_time: float, stale_after: float):
        if not stop_time > 0:
            raise ParameterError("abort_stop_time", f"abort_stop_time must be > 0 s, got {stop_time}")
        if not stale_after > 0:
            raise ParameterError("sensor_timeout", f"sensor_timeout must be > 0 s, got {stale_after}")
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

    @driver
    def sample_ok(self, t: float, sample, new_reading: bool = True) -> bool:
        """Check one plant reading; trip and return False if it must not be used.

        The wrenches are checked only when `new_reading` (the loop sees each 200 Hz reading two
        or three times; a bad one is never used, so it need not be checked again).
        """
        _, pose, twist, r, h, force_t = sample  # unpacked at once: cheaper than by name
        ok = finite_sample.floats(pose, twist, r, h, new_reading, FLOATS)
        if not ok:
            self.trip(t, NON_FINITE)
            return False
        late = stale(t, force_t, self.stale_after)
        if late:
            self.trip(t, stale_reason(t, force_t))
        return True

    def scale(self, t: float) -> float:
        """Factor applied to the commanded twist: 1 until tripped, then a ramp to 0."""
        if self.tripped_at is None:
            return 1.0
        return ramp.floats(t, self.tripped_at, self.stop_time, FLOATS)

    def at_rest(self, t: float) -> bool:
        return self.tripped_at is not None and at_rest(t, self.tripped_at, self.stop_time)
