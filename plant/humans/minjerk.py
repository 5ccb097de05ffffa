"""The virtual hand target: a minimum-jerk path to a point (Flash & Hogan 1985, "The coordination
of arm movements: an experimentally confirmed mathematical model", J Neurosci 5(7)).

The quintic that minimises the integrated squared jerk between a start with position p0 and
velocity v0 (zero acceleration) and a rest at p1, over `T`, with `tau = (t - t0) / T` clamped to
[0, 1] and D = p1 - p0:

    p(tau) = p0 + D s(tau) + v0 T r(tau),   s = 10 tau^3 - 15 tau^4 + 6 tau^5,
                                            r = tau - 6 tau^3 + 8 tau^4 - 3 tau^5

From rest (v0 = 0) this is the classic point-to-point profile: zero velocity and acceleration at
both ends, a bell-shaped speed peaking at 1.875 |D| / T half-way. A plan made while moving
(re-planning, v0 != 0) starts at the current velocity and still ends at rest on p1, so a hand
tracking it brakes into the goal. `quintic` is the law inside the move and `target` the whole
plan's, tau clamped, on one plan's floats (`MinJerk.at`) and on arrays of plans alike.
"""

from __future__ import annotations

from ..kernel import FLOATS, driver, law


@law
def quintic(tau, x0, y0, dx, dy, wx, wy, T):
    """The target (x, y, vx, vy) at 0 < tau < 1 of a plan from (x0, y0) over (dx, dy) in `T`, its
    start velocity's share of the path (wx, wy) = v0 T."""
    t2 = tau * tau
    t3 = t2 * tau
    s = t3 * (10.0 + tau * (-15.0 + 6.0 * tau))
    ds = t2 * (30.0 + tau * (-60.0 + 30.0 * tau))
    r = tau + t3 * (-6.0 + tau * (8.0 - 3.0 * tau))
    dr = 1.0 + t2 * (-18.0 + tau * (32.0 - 15.0 * tau))
    return x0 + dx * s + wx * r, y0 + dy * s + wy * r, (dx * ds + wx * dr) / T, (dy * ds + wy * dr) / T


@law
def target(t, t0, T, x0, y0, dx, dy, wx, wy, ops):
    """The target (x, y, vx, vy) at `t` of a plan made at `t0` (as `quintic`'s): at its start and start
    velocity before it, at rest at its end after it."""
    tau = (t - t0) / T
    before, after = tau <= 0.0, tau >= 1.0
    if ops.all(before):
        return x0, y0, wx / T, wy / T
    if ops.all(after):
        return x0 + dx, y0 + dy, 0.0, 0.0
    x, y, vx, vy = quintic(tau, x0, y0, dx, dy, wx, wy, T)
    if ops.any(before):  # (many plans, some not started)
        start_vx, start_vy = wx / T, wy / T
        x, y = ops.put(x, before, x0), ops.put(y, before, y0)
        vx, vy = ops.put(vx, before, start_vx), ops.put(vy, before, start_vy)
    if ops.any(after):  # (many plans, some ended)
        end_x, end_y = x0 + dx, y0 + dy
        x, y = ops.put(x, after, end_x), ops.put(y, after, end_y)
        vx, vy = ops.put(vx, after, 0.0), ops.put(vy, after, 0.0)
    return x, y, vx, vy


class MinJerk:
    __slots__ = ("t0", "duration", "x0", "y0", "dx", "dy", "wx", "wy", "end")

    def __init__(self, t0: float, duration: float, start: tuple[float, float], end: tuple[float, float],
                 velocity: tuple[float, float] = (0.0, 0.0)):
        if not duration > 0:
            raise ValueError(f"minimum-jerk duration must be > 0 s, got {duration}")
        self.t0 = t0
        self.duration = duration
        self.x0, self.y0 = start
        self.dx = end[0] - start[0]
        self.dy = end[1] - start[1]
        self.wx = velocity[0] * duration  # v0 T: the start velocity's share of the path, m
        self.wy = velocity[1] * duration
        self.end = (self.x0 + self.dx, self.y0 + self.dy)  # (x0 + dx, as `at` ends: not always the `end` given)

    @driver
    def at(self, t: float) -> tuple[float, float, float, float]:
        """(x, y, vx, vy) of the target at time t."""
        return target.floats(t, self.t0, self.duration, self.x0, self.y0, self.dx, self.dy, self.wx, self.wy, FLOATS)
