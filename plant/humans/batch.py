"""Many simulated humans acting together: `HumanPartner.act` over the trial axis.

The lock-step plant (`plant.trays.TrayBatch`) calls `HumanBatch.act` once per 500 Hz period for
every running trial whose partner is a plain `HumanPartner`. What `act` does every step is the
laws model.py's `act` calls, run on numpy arrays over the trials: the hand's point on the tray,
`arm` (the minimum-jerk target, the impedance about it or the follower's drag, the comfortable
limit, the tray's lag behind the plan, the escalated push and its ceiling) and `hand_wrench` (the
grasp's internal force, the gait's ripple, the wrist). Where one partner's floats take a branch
(a plan, a saturated hand, a push, a walk), the arrays compute it for every row if any row needs
it and take it where needed (plant/kernel.py). The looks at `perception_rate` (perception and
decisions, `HumanPartner._look`) are arrays too (looks.py), but for a look that decides
something, and the grasp, which stay each partner's own Python: before it the partner gets what
the last steps computed (`lagging`, `saturated`, `behind`, `aside`, `arm_force`) and its
look-state, after it the arrays take what the decision changed (plan, push, mode...). So a
partner ends in the state it ends in alone, events and all.

Only + - * / sqrt and comparisons are done on arrays (exact per element, whatever the batch); the
norms are square roots of sums of squares, as `act` has them, and the ripple's sine has libm's
bits (`plant.trig`). Python's `min`/`max` are `where`s (they differ from numpy's on NaN). The
yaw's cos and sin come from the caller, with libm's bits too.

Every array is one number per partner, x and y apart: a numpy operation on two contiguous rows of
a few hundred numbers costs a third of one that broadcasts an (n, 1) column or walks a strided
column of an (n, 2) array, and such fixed costs per call are most of this module's time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import columns
from ..columns import column
from ..kernel import ARRAYS
from ..protocol import Pose
from .looks import BatchLooks
from .model import LOOK_SLACK, HumanPartner, arm, hand_point, hand_wrench

_ACT = HumanPartner.act  # the scalar act these arrays reproduce


def batchable(partner) -> bool:
    """A partner `HumanBatch` can act for: a `HumanPartner` whose `act` is the model's own (not a
    subclass's, not patched) and that does not restart (plant/humans/restart.py)."""
    return type(partner) is HumanPartner and HumanPartner.act is _ACT and "act" not in vars(partner) \
        and not partner.restarts  # a restarting hard human acts alone (its pause is no array mode)


@dataclass(slots=True, eq=False, repr=False)
class HumanArrays:
    """Each batched partner's numbers, one per partner (1-D: the trial axis is the only one), row i
    `partners[i]`; joined and kept together (plant/columns.py)."""
    L: np.ndarray  # the hand's point on the tray, m along it from the handle
    stiffness: np.ndarray  # the arm's spring about the plan, N/m
    damping: np.ndarray  # and its damper, N s/m
    neg_follow_damping: np.ndarray  # minus the follower's drag without a plan, N s/m
    walking_speed: np.ndarray  # the speed above which the gait's ripple is felt, m/s
    gait_amplitude: np.ndarray  # the gait's ripple's amplitude along the motion, N
    gait_omega: np.ndarray  # its angular frequency, rad/s
    gait_phase: np.ndarray  # its phase, rad
    neg_wrist_stiffness: np.ndarray  # minus the wrist's stiffness, N m/rad
    wrist_damping: np.ndarray  # the wrist's damping, N m s/rad
    limit: np.ndarray  # the spring-damper's comfortable force, N
    limit_max: np.ndarray  # the whole hand force's ceiling, escalation included, N
    grasp_along: np.ndarray  # the grasp's internal force along the tray's +x, N
    grasp_t: np.ndarray  # when the hand grasps, s
    lead_x: np.ndarray  # the goal it leads to (NaN: none), x
    lead_y: np.ndarray  # and y
    look_dt: np.ndarray  # the look period, s
    waiting: np.ndarray  # not grasped yet
    next_look: np.ndarray  # when the next look is due, s
    n_looks: np.ndarray  # the looks so far
    has_path: np.ndarray  # a plan is held (the next eight are its MinJerk's fields)
    t0: np.ndarray  # the plan's start, s
    duration: np.ndarray  # its duration, s
    x0: np.ndarray  # its start, x
    y0: np.ndarray  # and y
    dx: np.ndarray  # its displacement, x
    dy: np.ndarray  # and y
    wx: np.ndarray  # its start velocity times its duration, x
    wy: np.ndarray  # and y
    lagging: np.ndarray  # the hand is at its comfortable limit pulling forward, behind its plan
    saturated: np.ndarray  # the hand is at its comfortable limit, either way
    behind: np.ndarray  # the tray's lag behind the plan toward its goal, m (< 0: ahead)
    aside: np.ndarray  # its distance from the plan across the line to the goal, m
    arm_force: np.ndarray  # |hand force| before the grasp's and the gait's terms, N
    felt_x: np.ndarray  # the hand's reaction to its last push, F_x
    felt_y: np.ndarray  # F_y
    felt_t: np.ndarray  # T_z


class HumanBatch(HumanArrays):
    """`HumanPartner`s (already `reset`) acting as one; row i is `partners[i]`."""

    def __init__(self, partners: list[HumanPartner]):
        self.partners = list(partners)
        ps = self.partners
        par = [h.params for h in ps]
        n = len(ps)
        self.L = column(h.handle_offset for h in ps)
        self.stiffness = column(p.stiffness for p in par)
        self.damping = column(p.damping for p in par)
        self.neg_follow_damping = column(-p.follow_damping for p in par)  # act's `-b * v` is (-b) v
        self.walking_speed = column(p.walking_speed for p in par)
        self.gait_amplitude = column(p.gait_amplitude for p in par)
        self.gait_omega = column(h.gait_omega for h in ps)
        self.gait_phase = column(h.gait_phase for h in ps)
        self.neg_wrist_stiffness = column(-p.wrist_stiffness for p in par)  # act's `-k * yaw` is (-k) yaw
        self.wrist_damping = column(p.wrist_damping for p in par)
        self.limit = column(h.limit for h in ps)
        self.limit_max = column(h.limit_max for h in ps)
        self.grasp_along = column(h.grasp_along for h in ps)
        self.grasp_t = column(h.grasp_t for h in ps)
        lead = [h.goals[h.lead_goal] if h.lead_goal is not None else (math.nan, math.nan) for h in ps]
        self.lead_x, self.lead_y = column(g[0] for g in lead), column(g[1] for g in lead)
        self.look_dt = column(h.look_dt for h in ps)
        self.waiting = column((h.mode == "wait" for h in ps), bool)
        self.next_look = column(h.next_look for h in ps)
        self.n_looks = column((h.n_looks for h in ps), np.int64)
        self.has_path = np.zeros(n, dtype=bool)
        self.t0, self.duration = np.zeros(n), np.ones(n)  # the plan (MinJerk's fields)
        self.x0, self.y0, self.dx, self.dy, self.wx, self.wy = (np.zeros(n) for _ in range(6))
        self.paths = [None] * n  # the plan each row's arrays hold
        self.lagging = column((h.lagging for h in ps), bool)
        self.saturated = column((h.saturated for h in ps), bool)
        self.behind = column(h.behind for h in ps)
        self.aside = column(h.aside for h in ps)
        self.arm_force = column(h.arm_force for h in ps)
        self.felt_x, self.felt_y, self.felt_t = np.zeros(n), np.zeros(n), np.zeros(n)  # each hand's reaction to its last push
        self.looking = BatchLooks(ps)  # perception, decisions and the escalated push
        for row in range(n):
            self._take_plan(row)

    def __len__(self) -> int:
        return len(self.partners)

    # ---- arrays <-> partners ----
    def _take_plan(self, row: int) -> None:
        """The arrays take partner `row`'s plan."""
        path = self.partners[row].path
        self.paths[row] = path
        if path is None:
            self.has_path[row] = False
            return
        self.has_path[row] = True
        self.t0[row], self.duration[row] = path.t0, path.duration
        self.x0[row], self.y0[row], self.dx[row], self.dy[row] = path.x0, path.y0, path.dx, path.dy
        self.wx[row], self.wy[row] = path.wx, path.wy

    def _give(self, rows, noise: bool = False) -> None:
        """Partners `rows` take what the steps computed (as `act` leaves it on the partner), their
        look schedule and their look-state (with their noise streams if `noise`: they leave)."""
        lagging, saturated = self.lagging[rows].tolist(), self.saturated[rows].tolist()
        behind, aside, arm = self.behind[rows].tolist(), self.aside[rows].tolist(), self.arm_force[rows].tolist()
        next_look, n_looks = self.next_look[rows].tolist(), self.n_looks[rows].tolist()
        partners = self.partners
        for k, row in enumerate(rows):
            h = partners[row]
            h.lagging, h.saturated, h.behind, h.aside, h.arm_force = lagging[k], saturated[k], behind[k], aside[k], arm[k]
            h.next_look, h.n_looks = next_look[k], n_looks[k]
        self.looking.store(rows, noise)

    def extend(self, other: "HumanBatch") -> None:
        """`other`'s partners join as the last rows."""
        columns.join(self, other)
        self.looking.extend(other.looking)
        self.partners.extend(other.partners)
        self.paths.extend(other.paths)

    def sync(self) -> None:
        """Every partner takes its state (done before partners leave the batch)."""
        self._give(list(range(len(self.partners))), noise=True)

    def keep(self, keep: np.ndarray, give: bool = True) -> None:
        """Only the partners where `keep` is True stay; the others leave, taking their state if `give`
        (not for trials that have ended: nothing reads their partner again)."""
        gone = np.flatnonzero(~keep).tolist()
        if gone and give:
            self._give(gone, noise=True)
        kept = np.flatnonzero(keep)
        columns.keep(self, kept)
        self.looking.keep(keep)
        rows = kept.tolist()
        self.partners = [self.partners[i] for i in rows]
        self.paths = [self.paths[i] for i in rows]

    # ---- the 500 Hz step ----
    def act(self, t, hx, hy, yaw, c, s, hvx, hvy, wz, on_error) -> np.ndarray:
        """`HumanPartner.act` of every partner, as a (3, n) array of wrenches (F_x, F_y, T_z rows):
        each partner's clock `t`, its handle's pose (hx, hy, yaw) and velocity (hvx, hvy, wz), as the
        plant passes them, and c, s the yaw's cos and sin (libm's bits), one array each.
        A partner that raises is reported as `on_error(row, exc)` and pushes nothing this step."""
        with np.errstate(all="ignore"):  # NaN and division by zero propagate as in the scalar act
            t = np.full(len(self.partners), t, dtype=float) if np.ndim(t) == 0 else np.asarray(t, dtype=float)
            return self._act(t, hx, hy, yaw, c, s, hvx, hvy, wz, on_error)

    def _look(self, t, rows, hand_at, failed, on_error) -> None:
        """The due partners' looks (`HumanPartner._look`): as arrays (looks.py), but for the looks
        that decide something, which each partner's own `_react` finishes from the state the
        arrays hand it; the arrays then take back its plan and look-state."""
        sel = slice(None) if len(rows) == len(self.partners) else rows  # every partner (they look together): views
        n_looks = self.n_looks[sel] = self.n_looks[sel] + 1
        self.next_look[sel] = n_looks * self.look_dt[sel] - LOOK_SLACK  # each partner's `n_looks * look_dt - LOOK_SLACK`
        looking = self.looking
        hand = (self.look_dt[sel], self.behind[sel], self.saturated[sel], self.lagging[sel], self.arm_force[sel])
        cx, cy, vx, vy = hand_at
        deciding = looking.look(t[sel], rows, cx[sel], cy[sel], vx[sel], vy[sel], self.felt_x[sel], self.felt_y[sel],
                                hand).tolist()
        if not deciding:
            return
        self._give(deciding)
        partners, paths = self.partners, self.paths
        for row in deciding:
            h = partners[row]
            try:
                h._react(float(t[row]), h.perception.reading, *(float(v[row]) for v in hand_at))
            except Exception as exc:  # noqa: BLE001 - this partner fails, the others go on
                on_error(row, exc)
                failed.append(row)
                continue
            looking.load(row)
            if h.path is not paths[row]:
                self._take_plan(row)

    def _act(self, t, hx, hy, yaw, c, s, hvx, hvy, wz, on_error) -> np.ndarray:
        failed = []
        active = None  # None: every partner has grasped
        if np.count_nonzero(self.waiting):
            grasping = self.waiting & (t >= self.grasp_t)
            for row in np.flatnonzero(grasping).tolist():
                h = self.partners[row]
                try:
                    h._grasp(float(t[row]), Pose(float(hx[row]), float(hy[row]), float(yaw[row])))
                except Exception as exc:  # noqa: BLE001
                    on_error(row, exc)
                    failed.append(row)
                self.next_look[row], self.n_looks[row] = h.next_look, h.n_looks
                self.looking.load(row)
            self.waiting = self.waiting & ~grasping
            if np.count_nonzero(self.waiting):
                active = ~self.waiting
        cx, cy, vx, vy = hand_point(hx, hy, hvx, hvy, wz, c, s, self.L)

        due = t >= self.next_look
        if active is not None:
            due &= active
        if failed:
            due[failed] = False
        if np.count_nonzero(due):
            self._look(t, np.flatnonzero(due), (cx, cy, vx, vy), failed, on_error)

        # The plans are the batch's own columns (MinJerk's fields); one waiting to grasp has none, so
        # its lag stays, and its hand's state and push are taken back below.
        fx, fy, magnitude, saturated, lagging, self.behind, self.aside = arm(
            t, cx, cy, vx, vy, self, self.has_path, self.behind, self.aside, self.looking.push, self.stiffness,
            self.damping, self.neg_follow_damping, self.limit, self.limit_max, self.lead_x, self.lead_y, ARRAYS)
        if active is None:
            self.lagging, self.saturated, self.arm_force = lagging, saturated, magnitude
        else:
            self.lagging = np.where(active, lagging, self.lagging)
            self.saturated = np.where(active, saturated, self.saturated)
            self.arm_force = np.where(active, magnitude, self.arm_force)
        out = np.array(hand_wrench(fx, fy, t, vx, vy, c, s, yaw, wz, self.grasp_along, self.walking_speed,
                                   self.gait_amplitude, self.gait_omega, self.gait_phase, self.neg_wrist_stiffness,
                                   self.wrist_damping, ARRAYS))
        if active is not None:
            out[:, ~active] = 0.0
        if failed:
            out[:, failed] = 0.0
        self.felt_x, self.felt_y, self.felt_t = -out
        return out
