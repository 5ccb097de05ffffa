"""The simulated human: a `Partner` with a goal, a commitment, an arm and a perception of the partner.

Modes (logged in `events` as they change):

- `wait`   before the grasp: no force. The grasp comes `grasp_reaction` after the start signal
           (t = 0, the paper's first beep); from then on the hand squeezes or stretches the tray.
- `hold`   grasped, not yet moving (the protocol's second beep has sounded, the subject is
           about to go): the arm is relaxed, it lets the partner move the tray with a light
           drag (`follow_damping`) and does not hold it in place, so only the grasp's internal
           force loads the handle. Lasts `onset_delay` after the grasp.
- `lead`   toward its own goal (hard, soft): the virtual hand target moves on a minimum-jerk
           plan to the goal (Flash & Hogan 1985), its duration growing with the distance as
           Fitts' law has it (`move_duration`, `target_width`); the hand is an impedance
           (spring-damper) about that plan, its force limited to a comfortable `force_limit`,
           so carried ahead of plan it brakes, and the move ends at rest, as people's own and
           jointly carried point-to-point moves do (Mielke, Townsend & Killpack 2017; Noohi,
           Zefran & Patton 2016). A move not going as planned with no goal in dispute (the
           hand at its limit, or carried ahead by a partner heading to the same goal) is
           re-timed: a fresh plan from the tray's position and speed.
           Resisted (the partner is felt pulling elsewhere), both add an escalating push toward
           their goal: it grows at `escalation_rate`, is used only as far as the tray lags the
           plan or is pulled off its line, and is let go over `release_time` once no longer
           resisted; the whole hand force never exceeds `force_limit_max`. Soft gives up once
           resistance has persisted `patience_time` or its own push reaches `patience_force`;
           hard never gives up.
- `follow` compliant (none from the start, soft after giving up): a light drag only, perceiving
           where the partner pulls. Left without a lead for `initiative_after`, soft resumes its
           own goal and none picks one.
- `help`   toward the goal it perceived the partner wants, on a fresh minimum-jerk plan (re-timed
           as in `lead`); it keeps perceiving and re-adopts if the partner pulls consistently
           elsewhere.

Every decision acts `reaction_time` after it is made. Per trial, with the subject's odds: a goal
swap (the mirrored goal is taken for the assigned one, the paper's "mistakenly swapping the goal
location") and indecision (all force limits scaled by `indecision_scale`). All randomness comes
from the Generator given to `reset`, drawn in a fixed order. The grasp squeezes the tray (pushes
it toward the partner) or, with `stretch_prob`, stretches it (pulls it back).

`act` is called every 500 Hz physics step; its arithmetic is two laws, `arm` and `hand_wrench`
(composed of the laws before them), which `batch.py` runs over many partners' arrays (floats here,
with `FLOATS`); perception and decisions run at `perception_rate`, at its multiples of the trial's
clock (from the first at or after the grasp), so every subject of a study looks at the same moments.
"""

from __future__ import annotations

import math
from math import cos, sin, sqrt

from ..kernel import FLOATS, driver, law
from ..protocol import Pose, Twist, Wrench, ZERO_WRENCH, new
from .minjerk import MinJerk, target
from .params import HumanParams, check_commitment
from .perception import Noise, Perception
from .restart import standoff

_TWO_PI = 2.0 * math.pi
# s: a look falls due this much before its multiple of the perception period, so that the plant's
# clock (a running sum of dt) and the multiple (n / perception_rate), which round apart, agree on it
LOOK_SLACK = 1e-9

# Every event a simulated human logs, (t, name, detail): what an intent protocol's annotation may
# start its action phase on (a decision is logged as decide_<action> one reaction time before it acts).
ACTIONS = ("help", "lead", "pause", "give_up")
EVENTS = ("start_signal", "grasp", "indecisive", "lead", "goal_swap", "help", "follow", "escalate", "escalate_stop",
          "pause", *(f"decide_{action}" for action in ACTIONS))


@law
def hand_point(hx, hy, hvx, hvy, wz, c, s, L):
    """The hand's point on the tray, `L` along it from the handle, and its velocity (cx, cy, vx, vy)."""
    return hx + c * L, hy + s * L, hvx - wz * s * L, hvy + wz * c * L


@law
def impedance(tx, ty, tvx, tvy, cx, cy, vx, vy, k, b):
    """The arm's spring-damper about the plan's target: its force (fx, fy)."""
    return k * (tx - cx) + b * (tvx - vx), k * (ty - cy) + b * (tvy - vy)


@law
def onto(fx, fy, magnitude, cap):
    """(fx, fy), of `magnitude`, scaled onto the magnitude `cap`."""
    k = cap / magnitude
    return fx * k, fy * k


@law
def lag(tx, ty, cx, cy, dx, dy, ops):
    """How far the tray (cx, cy) is behind the target (tx, ty) toward the plan's end, (dx, dy) away,
    and off the line to it, m (< 0: ahead of the plan; both 0 at the end)."""
    d = ops.sqrt(dx * dx + dy * dy)
    far = d > 1e-9
    at_end = ops.invert(far)
    ex, ey = tx - cx, ty - cy
    along, across = ex * dx + ey * dy, abs(ex * dy - ey * dx)
    return ops.ratios(along, across, d, at_end)


@law
def push_used(push, behind, aside, stiffness, ops):
    """Of the escalated `push`, what wins the tray back onto its plan without outrunning it: no more
    than the hand's stiffness asks for the lag behind the plan and off its line."""
    ahead = ops.larger(behind, 0.0)
    cap = stiffness * ops.sqrt(ahead * ahead + aside * aside)
    return ops.smaller(push, cap)


@law
def pushed(fx, fy, push, cx, cy, gx, gy, ops):
    """The arm's force with `push` more toward the goal at (gx, gy): (fx, fy, its magnitude)."""
    dx, dy = gx - cx, gy - cy
    d = ops.sqrt(dx * dx + dy * dy)
    fx, fy = fx + push * dx / d, fy + push * dy / d
    return fx, fy, ops.sqrt(fx * fx + fy * fy)


@law
def walking(speed, walking_speed):
    """Whether the gait's ripple is felt: moving faster than a walk (and at all)."""
    return (speed > walking_speed) & (speed > 1e-9)


@law
def ripple(amplitude, omega, phase, t, speed, ops):
    """The gait's ripple along the motion, per m/s of it."""
    return amplitude * ops.sin(omega * t + phase) / speed


@law
def wrist(yaw, wz, neg_stiffness, damping):
    """The wrist's torque, holding the tray level."""
    return neg_stiffness * yaw - damping * wz


@law
def arm(t, cx, cy, vx, vy, plan, planned, behind, aside, push, stiffness, damping, neg_follow_damping, limit,
        limit_max, lead_x, lead_y, ops):
    """The arm's force at the hand's point (cx, cy), moving at (vx, vy): (fx, fy), its magnitude (what
    patience reads), whether it is `saturated` at the comfortable `limit` and `lagging` (pulling
    forward, behind its plan), and the tray's lag `behind` and `aside` its `plan` (a MinJerk's
    fields; kept as given where not `planned`). The hand is an impedance about the plan, both ways:
    carried ahead of it, the hand brakes (people's own and jointly carried point-to-point moves end
    at rest); without one, following or holding, it is a light drag (a relaxed arm waiting to go lets
    the partner move the tray). Resisted, it pushes harder toward its lead goal (lead_x, lead_y)
    with the escalated `push`, as far as the lag asks, the whole never past `limit_max`."""
    free = ops.invert(planned)
    if ops.any(planned):  # the impedance about the plan's target
        tx, ty, tvx, tvy = target(t, plan.t0, plan.duration, plan.x0, plan.y0, plan.dx, plan.dy, plan.wx, plan.wy, ops)
        fx, fy = impedance(tx, ty, tvx, tvy, cx, cy, vx, vy, stiffness, damping)
        dx, dy = plan.x0 + plan.dx - cx, plan.y0 + plan.dy - cy  # toward the plan's end
    if ops.all(free):  # the light drag
        fx, fy = neg_follow_damping * vx, neg_follow_damping * vy
    elif ops.any(free):  # (many hands, some without a plan)
        drag_x, drag_y = neg_follow_damping * vx, neg_follow_damping * vy
        fx, fy = ops.put(drag_x, planned, fx), ops.put(drag_y, planned, fy)
    magnitude = ops.sqrt(fx * fx + fy * fy)
    saturated = magnitude > limit
    lagging = saturated & planned
    if ops.any(lagging):  # at its limit pulling forward (behind plan), not braking
        forward = fx * dx + fy * dy > 0.0
        lagging = lagging & forward
    if ops.any(saturated):
        sx, sy = onto(fx, fy, magnitude, limit)
        fx, fy = ops.put(fx, saturated, sx), ops.put(fy, saturated, sy)
        magnitude = ops.put(magnitude, saturated, limit)
    if ops.any(planned):  # the tray's lag behind the plan toward its end (< 0: ahead of it)
        along, across = lag(tx, ty, cx, cy, dx, dy, ops)
        behind, aside = ops.put(along, free, behind), ops.put(across, free, aside)
    pushing = (push > 0.0) & planned
    if ops.any(pushing):  # resisted: push harder toward one's goal, never past the ceiling
        used = push_used(push, behind, aside, stiffness, ops)
        pushing = pushing & (used > 0.0)
        if ops.any(pushing):
            px, py, pm = pushed(fx, fy, used, cx, cy, lead_x, lead_y, ops)
            over = pushing & (pm > limit_max)
            if ops.any(over):
                sx, sy = onto(px, py, pm, limit_max)
                px, py, pm = ops.put(px, over, sx), ops.put(py, over, sy), ops.put(pm, over, limit_max)
            fx, fy = ops.put(fx, pushing, px), ops.put(fy, pushing, py)
            magnitude = ops.put(magnitude, pushing, pm)
    return fx, fy, magnitude, saturated, lagging, behind, aside


@law
def hand_wrench(arm_x, arm_y, t, vx, vy, c, s, yaw, wz, grasp_along, walking_speed, gait_amplitude, gait_omega,
                gait_phase, neg_wrist_stiffness, wrist_damping, ops):
    """The hand's wrench (fx, fy, torque): the arm's force (arm_x, arm_y) and what bodies add, the
    grasp's internal force along the tray (its yaw's cos and sin c, s) and the gait's ripple along
    the motion (vx, vy); and the wrist's torque."""
    fx, fy = arm_x + grasp_along * c, arm_y + grasp_along * s
    speed = ops.sqrt(vx * vx + vy * vy)
    moving = walking(speed, walking_speed)
    if ops.any(moving):
        r = ripple(gait_amplitude, gait_omega, gait_phase, t, speed, ops)
        rx, ry = fx + r * vx, fy + r * vy
        fx, fy = ops.put(fx, moving, rx), ops.put(fy, moving, ry)
    torque = wrist(yaw, wz, neg_wrist_stiffness, wrist_damping)
    return fx, fy, torque


@law
def leading(t, dt, reading, goal, last_conflict, last_resisted, lagging, escalating, push, release_rate,
            reaction_time, escalation_rate, release_time, limit_max, ops):
    """A leading partner's look at `t` (HumanPartner._while_leading), its `reading` of the partner
    (-1: none) against its own `goal`: whether a conflict was `recent` (within a reaction time),
    whether the hand is `resisted` (a conflict now, or lagging its plan after a recent one) or
    `released` (not resisted for a reaction time); the times of the last conflict and resistance;
    the escalated push, grown while resisted (never past `limit_max`), let go once released at the
    rate that lets it all go over `release_time` (fixed as the release begins)."""
    conflict = (reading >= 0) & (reading != goal)
    last_conflict = ops.where(conflict, t, last_conflict)
    since = t - last_conflict
    recent = since < reaction_time
    resisted = conflict | (lagging & recent)
    last_resisted = ops.where(resisted, t, last_resisted)
    quiet = t - last_resisted
    released = ops.invert(resisted) & (quiet >= reaction_time)
    stopping = released & escalating
    going_on = ops.invert(stopping)
    rate = ops.ratio(push, release_time, going_on)
    release_rate = ops.where(stopping, rate, release_rate)
    grown = push + escalation_rate * dt
    grown = ops.smaller(limit_max, grown)
    eased = push - release_rate * dt
    eased = ops.positive(eased)
    kept = ops.where(released, eased, push)
    push = ops.where(resisted, grown, kept)
    return recent, resisted, released, last_conflict, last_resisted, release_rate, push


@law
def resisted_for(resisted_time, resisted, dt, ops):
    """How long a soft partner has been resisted: dt more while resisted, dt less (not below 0) while not."""
    longer = resisted_time + dt
    shorter = resisted_time - dt
    shorter = ops.positive(shorter)
    return ops.where(resisted, longer, shorter)


@law
def retime_due(t, planned_t, reaction_time, saturated, reading, goal, behind, ops):
    """Whether a move toward `goal` is re-timed now (HumanPartner._retime): a reaction time since the
    last plan, and the hand at its limit, or the tray ahead of the plan with the partner read
    (`reading`, -1: none) as heading to the same goal."""
    early = t - planned_t < reaction_time
    ahead = behind < 0.0
    return ops.invert(early) & (saturated | ((reading == goal) & ahead))


class HumanPartner:
    """A simulated subject holding the handle `handle_offset` behind the tray centre (a negative
    offset: ahead of it, the far end of the tray, facing the other way)."""

    restarts = False  # a hard human stops and restarts in a standoff (restart.py); a study's `restart:` sets it

    def __init__(self, params: HumanParams, commitment: str, goal: int | None, handle_offset: float = 0.2275):
        check_commitment(commitment)
        if commitment == "none" and goal is not None:
            raise ValueError("a partner with commitment none has no goal")
        if commitment != "none" and goal is None:
            raise ValueError(f"a partner with commitment {commitment} needs a goal")
        self.params = params
        self.commitment = commitment
        self.goal = goal
        self.handle_offset = handle_offset
        self.side = 1.0 if handle_offset >= 0 else -1.0  # +1: behind the centre, the grasp squeezes toward +x
        self.events: list[tuple[float, str, str]] = []
        self.mode = "wait"

    # ---- Partner protocol ----
    def reset(self, goals, rng) -> None:
        p = self.params
        self.goals = [(float(x), float(y)) for x, y in goals]
        if self.goal is not None and not 0 <= self.goal < len(self.goals):
            raise ValueError(f"goal index {self.goal} is not in the layout ({len(self.goals)} goals)")
        self.reference_distance = sum(sqrt(x * x + y * y) for x, y in self.goals) / len(self.goals)
        self.rng = rng
        self.events = [(0.0, "start_signal", "first beep: grasp the handle")]
        # Per-trial draws, always all of them and in this order, so a seed means one trial.
        swap_draw, indecision_draw, phase_draw, swap_pick, stretch_draw = (float(v) for v in rng.random(5))
        self.noise = Noise(rng)
        self.swapped = self.goal is not None and len(self.goals) > 1 and swap_draw < p.swap_prob
        self.indecisive = indecision_draw < p.indecision_prob
        scale = p.indecision_scale if self.indecisive else 1.0
        self.limit = p.force_limit * scale  # the spring-damper's comfortable force
        self.limit_max = p.force_limit_max * scale  # the whole hand force, escalation included
        self.gait_phase = _TWO_PI * phase_draw
        self.gait_omega = _TWO_PI * p.gait_frequency
        squeeze = -p.grasp_force if stretch_draw < p.stretch_prob else p.grasp_force  # N toward the partner
        self.grasp_along = self.side * squeeze  # N along the tray's +x
        self.lead_goal = self._mirrored(self.goal, swap_pick) if self.swapped else self.goal
        self.lead_x = self.lead_y = math.nan  # where it leads to, from its first lead
        self.perception = Perception(
            self.goals, p.partner_damping, p.perception_noise, p.perception_tau,
            p.decisive_force, p.perceive_time, self.noise,
        )
        self.mode = "wait"
        self.path: MinJerk | None = None
        self.adopted: int | None = None
        self.pending: tuple[float, str, int | None] | None = None
        self.resisted_time = 0.0
        self.escalating = False
        self.push = 0.0  # N, the escalated push toward one's goal on top of the spring-damper
        self.last_resisted = 0.0
        self.last_conflict = -1.0  # s, the last reading of the partner heading elsewhere
        self.planned_t = 0.0  # s, when the current plan was made
        self.replans = 0  # plans re-timed from where the tray was
        self.release_rate = 0.0  # N/s, letting go of the escalated push
        self.given_up = False
        self.look_dt = 1.0 / p.perception_rate
        self.n_looks = 0  # looks are due at multiples of look_dt on the trial's clock
        self.next_look = 0.0
        self.arm_force = 0.0  # |hand force| before grasp and gait terms, N (what patience reads)
        self.standoff_time = 0.0
        # from a child of the trial's Generator (spawning leaves its stream as it was), and only with restarts
        # on: every other draw is the same either way
        self.will_restart = self.restarts and self.commitment == "hard" and \
            float(rng.spawn(1)[0].random()) < p.restart_prob
        self.saturated = False  # the hand is at its comfortable limit, either way
        self.lagging = False  # ... pulling forward: behind its plan
        self.behind = 0.0  # m, the tray's lag behind the plan toward its goal (< 0: ahead)
        self.aside = 0.0  # m, the tray's distance from the plan across the line to the goal
        self.grasp_t = p.grasp_reaction
        self.onset_t = p.grasp_reaction + p.onset_delay

    @driver
    def act(self, t: float, handle: Pose, handle_velocity: Twist, felt: Wrench) -> Wrench:
        if self.mode == "wait":
            if t < self.grasp_t:
                return ZERO_WRENCH
            self._grasp(t, handle)
        p = self.params
        hx, hy, yaw = handle  # (unpacked: cheaper than the fields by name, every period)
        hvx, hvy, wz = handle_velocity
        c, s = cos(yaw), sin(yaw)
        cx, cy, vx, vy = hand_point(hx, hy, hvx, hvy, wz, c, s, self.handle_offset)

        if t >= self.next_look:
            self.n_looks += 1
            self.next_look = self.n_looks * self.look_dt - LOOK_SLACK
            self._look(t, cx, cy, vx, vy, felt[0], felt[1])

        path = self.path
        fx, fy, self.arm_force, self.saturated, self.lagging, self.behind, self.aside = arm.floats(
            t, cx, cy, vx, vy, path, path is not None, self.behind, self.aside, self.push, p.stiffness, p.damping,
            -p.follow_damping, self.limit, self.limit_max, self.lead_x, self.lead_y, FLOATS)
        fx, fy, torque = hand_wrench.floats(
            fx, fy, t, vx, vy, c, s, yaw, wz, self.grasp_along, p.walking_speed, p.gait_amplitude, self.gait_omega,
            self.gait_phase, -p.wrist_stiffness, p.wrist_damping, FLOATS)
        return new(Wrench, (fx, fy, torque))

    # ---- decisions, at perception_rate ----
    def _look(self, t: float, cx: float, cy: float, vx: float, vy: float, felt_x: float, felt_y: float) -> None:
        reading = self.perception.update(self.look_dt, cx, cy, vx, vy, felt_x, felt_y)
        self._react(t, reading, cx, cy, vx, vy)

    def _react(self, t: float, reading: int | None, cx: float, cy: float, vx: float, vy: float) -> None:
        """What a look decides, given its reading of the partner."""
        dt = self.look_dt
        if self.pending is not None:
            if t >= self.pending[0]:
                _, action, goal = self.pending
                self.pending = None
                self._do(t, action, goal, cx, cy, vx, vy)
            return
        mode = self.mode
        if mode == "hold":
            if t >= self.onset_t:
                if self.commitment == "none":
                    self._enter_follow(t, "no goal: waits for the partner's lead")
                else:
                    self._start_lead(t, cx, cy, vx, vy)
        elif mode == "lead":
            self._while_leading(t, dt, reading, cx, cy, vx, vy)
        elif mode == "pause":
            if t >= self.restart_t:
                self._start_lead(t, cx, cy, vx, vy)
        elif mode == "follow":
            perceived = self.perception.perceived()
            if perceived is not None:
                self._decide(t, "help", perceived, f"perceives the partner heading to g{perceived + 1}")
            elif self.perception.quiet_time >= self.params.initiative_after:
                if self.commitment == "none":
                    goal = int(self.rng.integers(len(self.goals)))
                    self._decide(t, "help", goal, f"no lead from the partner: takes the initiative to g{goal + 1}")
                else:
                    self._decide(t, "lead", self.lead_goal, "no lead from the partner: resumes its own goal")
        elif mode == "help":
            perceived = self.perception.perceived()
            if perceived is not None and perceived != self.adopted:
                self._decide(t, "help", perceived, f"re-reads the partner: g{perceived + 1}, not g{self.adopted + 1}")
            else:
                self._retime(t, reading, self.adopted, cx, cy, vx, vy)

    @driver
    def _while_leading(self, t: float, dt: float, reading: int | None, cx: float, cy: float, vx: float, vy: float) -> None:
        """Hard and soft both push harder while resisted: the partner reads as heading elsewhere
        (a goal conflict), or the hand lags its plan at its comfortable limit within a reaction
        time of such a reading. A hand at its limit, behind or ahead of its plan, with no one
        pulling elsewhere for a reaction time re-times the move instead: a fresh plan from where
        the tray is, at its pace (the gap is the conflict's legacy or the partner's other pace,
        and people re-plan a move that is not going as planned rather than fight over timing). Not resisted for a
        reaction time, the escalated push is let go over `release_time`. Soft also runs out of
        patience, hard never does."""
        p = self.params
        escalating, push = self.escalating, self.push
        recent, resisted, released, self.last_conflict, self.last_resisted, self.release_rate, self.push = leading(
            t, dt, -1 if reading is None else reading, self.lead_goal, self.last_conflict, self.last_resisted,
            self.lagging, escalating, push, self.release_rate, p.reaction_time, p.escalation_rate, p.release_time,
            self.limit_max, FLOATS)
        if not recent:
            self._retime(t, reading, self.lead_goal, cx, cy, vx, vy)
        if resisted and not escalating:
            self._log(t, "escalate", f"resisted: pushes harder than its {self.limit:.1f} N")
            self.escalating = True
        elif released and escalating:
            self._log(t, "escalate_stop", f"no longer resisted: lets go of its {push:.1f} N push")
            self.escalating = False
        if self.commitment != "soft":
            if self.will_restart:
                self.standoff_time, due = standoff.floats(self.standoff_time, resisted, dt, p.restart_after, FLOATS)
                if due:
                    self._decide(t, "pause", None, f"a standoff for {self.standoff_time:.2f} s: stops to restart")
            return
        self.resisted_time = resisted_for(self.resisted_time, resisted, dt, FLOATS)
        if self.resisted_time >= p.patience_time:
            self._decide(t, "give_up", None, f"resisted for {self.resisted_time:.2f} s: gives up and follows")
        elif self.arm_force >= p.patience_force:
            self._decide(t, "give_up", None, f"own push {self.arm_force:.1f} N past its patience: gives up and follows")

    @driver
    def _retime(self, t: float, reading: int | None, goal: int, cx: float, cy: float, vx: float, vy: float) -> None:
        """Re-time the move from where the tray is (a fresh plan at its pace, at most once per
        reaction time) when it is not going as planned with no goal in dispute: the hand is at its
        limit, behind or ahead of its plan, or the partner reads as heading to the same goal and
        carries the tray ahead of the plan (partners who agree share one pace: Reed, Patton &
        Peshkin 2007 found dyads splitting a move's acceleration and braking between them)."""
        now = retime_due(t, self.planned_t, self.params.reaction_time, self.saturated, -1 if reading is None else reading,
                         goal, self.behind, FLOATS)
        if now:
            ahead = self.behind < 0.0  # the tray is ahead of the plan: a re-plan need not arrive later
            due = self.path.t0 + self.path.duration if ahead and self.path is not None else None
            self.path = self._path_to(t, cx, cy, vx, vy, goal, due=due)
            self.planned_t = t
            self.saturated = self.lagging = False
            self.behind = 0.0
            self.replans += 1

    def _decide(self, t: float, action: str, goal: int | None, why: str) -> None:
        """A decision now; the hand acts on it one reaction time later."""
        self._log(t, f"decide_{action}", why)
        self.pending = (t + self.params.reaction_time, action, goal)

    def _do(self, t: float, action: str, goal: int | None, cx: float, cy: float, vx: float, vy: float) -> None:
        if action == "pause":
            self.will_restart = False  # once per trial
            self.path, self.push, self.escalating = None, 0.0, False
            self.restart_t = t + self.params.restart_pause
            self.mode = "pause"
            self._log(t, "pause", f"lets go, relaxed, for {self.params.restart_pause:.2f} s before restarting")
        elif action == "give_up":
            self.given_up = True
            self._enter_follow(t, "gave up its goal")
        elif action == "lead":
            self._start_lead(t, cx, cy, vx, vy)
        elif action == "help":
            self.adopted = goal
            self.path = self._path_to(t, cx, cy, vx, vy, goal)
            self.planned_t = t
            self.push = 0.0
            self.perception.forget()
            self.mode = "help"
            self._log(t, "help", f"helps toward g{goal + 1}")

    # ---- mode changes ----
    def _grasp(self, t: float, handle: Pose) -> None:
        self.mode = "hold"
        self.n_looks = math.ceil((t - LOOK_SLACK) / self.look_dt)  # the first look at or after the grasp
        self.next_look = self.n_looks * self.look_dt - LOOK_SLACK
        kind = "squeezes" if self.grasp_along >= 0 else "stretches"
        self._log(t, "grasp", f"{kind} the tray with {abs(self.grasp_along):.1f} N")
        if self.indecisive:
            self._log(t, "indecisive", f"force limits scaled by {self.params.indecision_scale:g}")

    def _start_lead(self, t: float, cx: float, cy: float, vx: float, vy: float) -> None:
        if self.swapped and not any(name == "goal_swap" for _, name, _ in self.events):
            self._log(t, "goal_swap", f"heads to g{self.lead_goal + 1} instead of g{self.goal + 1}")
        self.lead_x, self.lead_y = self.goals[self.lead_goal]
        self.path = self._path_to(t, cx, cy, vx, vy, self.lead_goal)
        self.planned_t = t
        self.mode = "lead"
        self.resisted_time = 0.0
        self._log(t, "lead", f"{self.commitment} goal g{self.lead_goal + 1}")

    def _enter_follow(self, t: float, why: str) -> None:
        self.mode = "follow"
        self.path = None
        self.push = 0.0
        self.escalating = False
        self.adopted = None
        self.perception.forget()
        self._log(t, "follow", why)

    def _path_to(self, t: float, cx: float, cy: float, vx: float, vy: float, goal: int,
                 due: float | None = None) -> MinJerk:
        """A fresh minimum-jerk plan from here to rest on `goal`, along the straight line, starting
        at the tray's current speed toward the goal (none if it moves away: the hand brakes that).

        Its duration grows with the distance d as Fitts' law has it (Shannon form, MacKenzie 1992):
        T(d) = move_duration * log2(1 + d / target_width) / log2(1 + D / target_width), D the
        layout's mean goal distance. A plan made while moving toward the goal at v is no longer
        than 2 d / v: a quintic from v to rest over d never reverses while v T <= 2 d, so a person
        carried fast arrives sooner rather than backing up. Re-timed with the tray ahead of the plan
        (a partner carries it), it arrives no later than the plan it replaces was `due`: a slow
        subject carried along does not re-plan its own long move from every point of the way
        (which would put its arrival off further at every re-plan).
        """
        p = self.params
        gx, gy = self.goals[goal]
        dx, dy = gx - cx, gy - cy
        d = sqrt(dx * dx + dy * dy)
        w = p.target_width
        duration = p.move_duration * math.log2(1.0 + d / w) / math.log2(1.0 + self.reference_distance / w)
        toward = max(0.0, (vx * dx + vy * dy) / d) if d > 1e-9 else 0.0
        if due is not None:
            duration = min(duration, due - t)
        if toward > 0.0:
            duration = min(duration, 2.0 * d / toward)
        duration = max(duration, self.look_dt)
        velocity = (toward * dx / d, toward * dy / d) if toward > 0.0 else (0.0, 0.0)
        return MinJerk(t, duration, (cx, cy), (gx, gy), velocity)

    def _mirrored(self, goal: int, pick: float) -> int:
        """The goal a subject confuses with `goal`: its mirror image across the layout (g1 <-> g3);
        the middle goal is confused with either neighbour."""
        n = len(self.goals)
        mirror = n - 1 - goal
        if mirror != goal:
            return mirror
        others = [k for k in range(n) if k != goal]
        return others[min(int(pick * len(others)), len(others) - 1)]

    def _log(self, t: float, name: str, detail: str) -> None:
        self.events.append((round(t, 6), name, detail))
