"""What a subject reads of the partner's intent from what the hand can sense.

At the handle a person senses the tray's motion and the force the tray pushes back with (`felt`,
the reaction to their own push). A subject who has practised with the partner knows roughly
what it costs to move it (`partner_damping`, N s/m), so the part of the motion their own push
does not explain is the partner's doing:

    P = partner_damping * v_tray + felt          (felt = -own push)

P is the perceived partner force: near zero when the partner only follows, pointing where the
partner pulls when it pulls. It is read with Gaussian noise (`perception_noise`, N per axis)
and low-passed (`perception_tau`). A reading is the goal P points at best, if |P| reaches
`decisive_force` and P points within `MAX_READ_ANGLE_DEG` of that goal; otherwise "no intent"
(an idle, indecisive or merely following partner). Consistent readings accumulate as evidence;
a goal is perceived once its evidence reaches `perceive_time`.
"""

from __future__ import annotations

import math

from ..kernel import FLOATS, driver, law

MAX_READ_ANGLE_DEG = 60.0  # a pull further than this from every goal (e.g. backwards) reads as no goal
_COS_READ = math.cos(math.radians(MAX_READ_ANGLE_DEG))


@law
def felt_partner(p, damping, v, felt, sigma, noise, gain):
    """One axis of the partner's force as the hand perceives it, low-passed with `gain`: the tray's
    drag at its velocity `v` and its push back `felt`, with a noisy reading (`noise` standard normal)."""
    raw = damping * v + felt + sigma * noise
    return p + (raw - p) * gain


@law
def goal_cosine(px, py, magnitude, gx, gy, cx, cy, ops):
    """Whether the goal at (gx, gy) is under the tray centre (cx, cy), within 1e-6 m (no direction
    to read), and else the cosine between the perceived force (px, py) of `magnitude` and the way to it."""
    dx, dy = gx - cx, gy - cy
    d = ops.sqrt(dx * dx + dy * dy)
    near = d < 1e-6
    dot = px * dx + py * dy
    scale = magnitude * d
    return near, ops.ratio(dot, scale, near)
@law
def pick(best, best_cos, goal, near, cos, ops):
    """Goal `goal`'s turn in a reading, the goals taken in order: it is the goal read so far (`best`,
    -1: none) if it is not under the tray (`near`) and the force points at it closer than at the best
    so far (`best_cos`, the reading cone's edge to begin with)."""
    better = ops.invert(near) & (cos > best_cos)
    return ops.where(better, goal, best), ops.where(better, cos, best_cos)


@law
def vote(evidence, read, dt, ops):
    """One goal's evidence after a look `dt` after the last: the goal read (`read`) gains dt, any
    other loses it (never below 0)."""
    gained = evidence + dt
    lost = evidence - dt
    lost = ops.positive(lost)
    some = evidence > 0.0
    lost = ops.where(some, lost, evidence)
    return ops.where(read, gained, lost)


@law
def quiet_for(quiet_time, read, dt, ops):
    """Time since the last decisive reading, after a look `dt` after the last."""
    longer = quiet_time + dt
    return ops.where(read, 0.0, longer)


@law
def first_reached(found, goal, evidence, perceive_time, ops):
    """The goal perceived so far (`found`, -1: none), the goals taken in order: `goal` if none
    before it was and its evidence has reached `perceive_time`."""
    first = (found < 0) & (evidence >= perceive_time)
    return ops.where(first, goal, found)


_NOISE_BLOCK = 2048


class Noise:
    """Standard normal draws from the trial's Generator, fetched in blocks (one numpy call per
    block, not per step); deterministic for a given Generator state."""

    __slots__ = ("rng", "buffer", "i")

    def __init__(self, rng):
        self.rng = rng
        self.buffer: list[float] = []
        self.i = 0

    def next(self) -> float:
        if self.i >= len(self.buffer):
            self.buffer = self.rng.standard_normal(_NOISE_BLOCK).tolist()
            self.i = 0
        value = self.buffer[self.i]
        self.i += 1
        return value


class Perception:
    def __init__(self, goals: list[tuple[float, float]], partner_damping: float, noise_std: float,
                 tau: float, decisive_force: float, perceive_time: float, noise: Noise):
        self.goals = [(float(x), float(y)) for x, y in goals]
        self.partner_damping = partner_damping
        self.noise_std = noise_std
        self.tau = tau
        self.decisive_force = decisive_force
        self.perceive_time = perceive_time
        self.noise = noise
        self.px = 0.0  # low-passed perceived partner force, N
        self.py = 0.0
        self.reading: int | None = None
        self.evidence = [0.0] * len(self.goals)
        self.quiet_time = 0.0  # s since the last decisive reading

    def forget(self) -> None:
        """Drop the accumulated evidence (a new question: where does the partner want to go now?)."""
        self.evidence = [0.0] * len(self.goals)
        self.quiet_time = 0.0

    @property
    def force(self) -> float:
        return math.sqrt(self.px * self.px + self.py * self.py)

    @driver
    def update(self, dt: float, cx: float, cy: float, vx: float, vy: float, felt_x: float, felt_y: float) -> int | None:
        """One look, `dt` after the previous: tray centre (cx, cy) moving at (vx, vy), the tray
        pushing back on the hand with (felt_x, felt_y). Returns this look's reading."""
        sigma, damping = self.noise_std, self.partner_damping
        n0 = self.noise.next()
        n1 = self.noise.next()
        a = dt / self.tau
        if a > 1.0:
            a = 1.0
        self.px = felt_partner(self.px, damping, vx, felt_x, sigma, n0, a)
        self.py = felt_partner(self.py, damping, vy, felt_y, sigma, n1, a)
        reading = self.read(cx, cy)
        read = reading is not None
        self.quiet_time = quiet_for(self.quiet_time, read, dt, FLOATS)
        self.reading = reading
        if not read:
            return None
        evidence = self.evidence
        for k in range(len(evidence)):
            evidence[k] = vote(evidence[k], k == reading, dt, FLOATS)
        return reading

    @driver
    def read(self, cx: float, cy: float) -> int | None:
        """The goal the current perceived force points at, or None (not decisive / no goal)."""
        px, py = self.px, self.py
        magnitude = math.sqrt(px * px + py * py)
        if magnitude < self.decisive_force:
            return None
        best, best_cos = -1, _COS_READ
        for k, (gx, gy) in enumerate(self.goals):
            near, cos = goal_cosine(px, py, magnitude, gx, gy, cx, cy, FLOATS)
            best, best_cos = pick(best, best_cos, k, near, cos, FLOATS)
        return None if best < 0 else best

    @driver
    def perceived(self) -> int | None:
        """The goal whose evidence has reached `perceive_time`, or None."""
        found, perceive_time = -1, self.perceive_time
        for k, e in enumerate(self.evidence):
            found = first_reached(found, k, e, perceive_time, FLOATS)
        return None if found < 0 else found
