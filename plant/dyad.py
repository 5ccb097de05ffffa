"""Two simulated partners carrying the pymunk tray, one at each handle: the human-human baseline.

No robot grip: the tray is a free pymunk body, and each partner's wrench is applied at its own
handle, partner `a` at the -x handle (where the human holds the robot's tray) and partner `b` at
the +x end (where the robot grips it), facing `a`. Each hand feels the reaction to its own last
push, as in `plant.tray`. With no robot admittance to damp it, each partner's walking body
also resists the handle moving relative to the ground (`body_damping`, N s/m per partner,
applied through the hand): without it the grasp forces alone drift a free tray away before both
hands hold it. The stretch force is F_a - F_b in the tray frame (the authors'
human-human analysis), so two partners pulling the tray apart read positive along x.

`run_dyad` steps the world until the tray is on a goal site (the third beep) or the time limit,
and records what a human-human study measures: the partners' events, who headed where and when,
and the stretch force.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import pymunk

from .goals import GoalLayout
from .humans import HumanPartner
from .protocol import Pose, Twist, Wrench, ZERO_WRENCH
from .tray import TrayParams


@dataclass
class DyadRun:
    """What one human-human trial came to."""

    start_t: float | None  # both hands grasped (the second beep), s
    end_t: float  # the tray on a goal site, or the time limit, s
    goal_reached: int | None
    headings: list = field(default_factory=list)  # (t, heading of a, heading of b) at every change
    peak_stretch: float = 0.0  # N, largest |F_str| in the tray plane
    events: tuple = ((), ())  # each partner's (t, name, detail) log


def heading(partner: HumanPartner):
    """Where a partner is heading: a goal index, "follow" (compliant, goes anywhere) or None (not yet moving)."""
    if partner.mode == "lead":
        return partner.lead_goal
    if partner.mode == "help":
        return partner.adopted
    if partner.mode == "follow":
        return "follow"
    return None


class DyadWorld:
    def __init__(self, tray: TrayParams, goals: GoalLayout, a: HumanPartner, b: HumanPartner, body_damping: float = 0.0):
        if a.handle_offset <= 0 or b.handle_offset >= 0:
            raise ValueError("partner a holds the -x handle (handle_offset > 0), b the +x end (handle_offset < 0)")
        if not body_damping >= 0:
            raise ValueError(f"body_damping must be >= 0 N s/m, got {body_damping}")
        self.tray, self.goals, self.partners = tray, goals, (a, b)
        self.body_damping = body_damping
        self.space = pymunk.Space()
        moment = pymunk.moment_for_box(tray.mass, (tray.length, tray.width))
        self.body = pymunk.Body(tray.mass, moment)
        self.shape = pymunk.Poly.create_box(self.body, (tray.length, tray.width))
        self.space.add(self.body, self.shape)
        self.felt = [ZERO_WRENCH, ZERO_WRENCH]
        self.t = 0.0

    def reset(self, rng) -> None:
        streams = rng.spawn(2)  # one child stream per partner: each partner's draws are its own
        for partner, stream in zip(self.partners, streams):
            partner.reset(list(self.goals.positions), stream)

    def step(self, dt: float) -> tuple[Wrench, Wrench]:
        body = self.body
        x, y = body.position
        yaw = body.angle
        vx, vy = body.velocity
        wz = body.angular_velocity
        c, s = math.cos(yaw), math.sin(yaw)
        fx_total = fy_total = tz_total = 0.0
        forces = []
        for i, partner in enumerate(self.partners):
            rx, ry = -c * partner.handle_offset, -s * partner.handle_offset  # centre -> handle
            handle = Pose(x + rx, y + ry, yaw)
            velocity = Twist(vx - wz * ry, vy + wz * rx, wz)
            f = partner.act(self.t, handle, velocity, self.felt[i])
            if partner.mode != "wait":  # the body is coupled to the tray once the hand holds it
                f = Wrench(f.fx - self.body_damping * velocity.vx, f.fy - self.body_damping * velocity.vy, f.tz)
            self.felt[i] = Wrench(-f.fx, -f.fy, -f.tz)
            forces.append(f)
            fx_total += f.fx
            fy_total += f.fy
            tz_total += f.tz + rx * f.fy - ry * f.fx
        body.force = (fx_total, fy_total)
        body.torque = tz_total
        self.space.step(dt)
        self.t += dt
        return forces[0], forces[1]

    @property
    def pose(self) -> Pose:
        x, y = self.body.position
        return Pose(x, y, self.body.angle)


def run_dyad(world: DyadWorld, rng, duration: float, dt: float = 0.002) -> DyadRun:
    """One trial: from the first beep (t = 0) until the tray is on a goal site or `duration` has passed."""
    world.reset(rng)
    a, b = world.partners
    run = DyadRun(start_t=None, end_t=duration, goal_reached=None)
    last = None
    steps = int(round(duration / dt))
    for _ in range(steps):
        fa, fb = world.step(dt)
        t = world.t
        if run.start_t is None and a.mode != "wait" and b.mode != "wait":
            run.start_t = t
        now = (heading(a), heading(b))
        if now != last:
            run.headings.append((round(t, 6), *now))
            last = now
        yaw = world.body.angle
        c, s = math.cos(yaw), math.sin(yaw)
        sx, sy = fa.fx - fb.fx, fa.fy - fb.fy
        run.peak_stretch = max(run.peak_stretch, math.hypot(c * sx + s * sy, -s * sx + c * sy))
        if run.start_t is not None:
            x, y, _ = world.pose
            goal = world.goals.at_goal(x, y)
            if goal is not None:
                run.goal_reached, run.end_t = goal, t
                break
    run.events = (tuple(a.events), tuple(b.events))
    return run
