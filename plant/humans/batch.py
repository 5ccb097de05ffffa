"""Many simulated humans acting together: `HumanPartner.act` over the trial axis.

The lock-step plant (`plant.trays.TrayBatch`) calls `HumanBatch.act` once per 500 Hz period for
every running trial whose partner is a plain `HumanPartner`. What `act` does every step -- the
hand's point on the tray, the minimum-jerk target (`MinJerk.at`), the impedance about it or the
follower's drag, the comfortable limit, the tray's lag behind the plan, the escalated push and
its ceiling, the grasp's internal force, the gait's ripple, the wrist -- is numpy arrays over the
trials, operation for operation in `act`'s order. What runs at `perception_rate` (perception and
decisions, `HumanPartner._look`) and the grasp stay each partner's own Python: before a look the
partner gets what the last steps computed (`lagging`, `saturated`, `behind`, `aside`,
`arm_force`), after it the arrays take what the decision changed (plan, push). So a partner
ends in the state it ends in alone, events and all.

Only + - * / and comparisons are done on arrays (exact per element, whatever the batch); the
norms are `math.hypot` and the ripple's sine `math.sin`, element by element, as `act` has them
(numpy's hypot and sin need not give the same bits). Python's `min`/`max` are `where`s (they
differ from numpy's on NaN). The yaw's cos and sin come from the caller, computed by `math.cos`
and `math.sin` of the same yaw.
"""

from __future__ import annotations

import math

import numpy as np

from ..protocol import Pose
from .model import _TWO_PI, HumanPartner

_ACT = HumanPartner.act  # the scalar act these arrays reproduce


def batchable(partner) -> bool:
    """A partner `HumanBatch` can act for: a `HumanPartner` whose `act` is the model's own (not a
    subclass's, not patched)."""
    return type(partner) is HumanPartner and HumanPartner.act is _ACT and "act" not in vars(partner)


def _hypot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.fromiter(map(math.hypot, x.tolist(), y.tolist()), float, len(x))


# Arrays over the partners, filtered together by `keep`.
_FIELDS = ("L", "stiffness", "damping", "follow_damping", "walking_speed", "gait_amplitude", "gait_omega",
           "gait_phase", "wrist_stiffness", "wrist_damping", "limit", "limit_max", "grasp_along", "grasp_t",
           "lead_x", "lead_y", "waiting", "next_look", "push", "has_path", "t0", "T", "x0", "y0", "dx", "dy",
           "wx", "wy", "end_x", "end_y", "lagging", "saturated", "behind", "aside", "arm_force",
           "felt_x", "felt_y")


class HumanBatch:
    """`HumanPartner`s (already `reset`) acting as one; row i is `partners[i]`."""

    def __init__(self, partners: list[HumanPartner]):
        self.partners = list(partners)
        ps = self.partners
        par = [h.params for h in ps]

        def col(values, dtype=float):
            return np.array(list(values), dtype=dtype)

        self.L = col(h.handle_offset for h in ps)
        self.stiffness = col(p.stiffness for p in par)
        self.damping = col(p.damping for p in par)
        self.follow_damping = col(p.follow_damping for p in par)
        self.walking_speed = col(p.walking_speed for p in par)
        self.gait_amplitude = col(p.gait_amplitude for p in par)
        self.gait_omega = col(_TWO_PI * p.gait_frequency for p in par)  # act's `_TWO_PI * f * t` is (2 pi f) t
        self.gait_phase = col(h.gait_phase for h in ps)
        self.wrist_stiffness = col(-p.wrist_stiffness for p in par)  # act's `-k * yaw` is (-k) yaw
        self.wrist_damping = col(p.wrist_damping for p in par)
        self.limit = col(h.limit for h in ps)
        self.limit_max = col(h.limit_max for h in ps)
        self.grasp_along = col(h.grasp_along for h in ps)
        self.grasp_t = col(h.grasp_t for h in ps)
        lead = [h.goals[h.lead_goal] if h.lead_goal is not None else (math.nan, math.nan) for h in ps]
        self.lead_x = col(g[0] for g in lead)
        self.lead_y = col(g[1] for g in lead)
        n = len(ps)
        self.waiting = col((h.mode == "wait" for h in ps), bool)
        self.next_look = col(h.next_look for h in ps)
        self.push = col(h.push for h in ps)
        self.has_path = np.zeros(n, dtype=bool)
        for name in ("t0", "T", "x0", "y0", "dx", "dy", "wx", "wy", "end_x", "end_y"):
            setattr(self, name, np.zeros(n))
        self.T[:] = 1.0
        self.lagging = col((h.lagging for h in ps), bool)
        self.saturated = col((h.saturated for h in ps), bool)
        self.behind = col(h.behind for h in ps)
        self.aside = col(h.aside for h in ps)
        self.arm_force = col(h.arm_force for h in ps)
        self.felt_x = np.zeros(n)  # what each hand feels: the reaction to its last push (x, y)
        self.felt_y = np.zeros(n)
        for row in range(n):
            self._take_plan(row)

    def __len__(self) -> int:
        return len(self.partners)

    # ---- arrays <-> partners ----
    def _take_plan(self, row: int) -> None:
        """The arrays take what partner `row`'s decisions change (its plan, push, per-step readings)."""
        h = self.partners[row]
        path = h.path
        self.push[row] = h.push
        self.lagging[row] = h.lagging
        self.saturated[row] = h.saturated
        self.behind[row] = h.behind
        self.aside[row] = h.aside
        if path is None:
            self.has_path[row] = False
            return
        self.has_path[row] = True
        self.t0[row], self.T[row] = path.t0, path.duration
        self.x0[row], self.y0[row], self.dx[row], self.dy[row] = path.x0, path.y0, path.dx, path.dy
        self.wx[row], self.wy[row] = path.wx, path.wy
        self.end_x[row], self.end_y[row] = path.end

    def _give(self, rows) -> None:
        """Partners `rows` take what the steps computed (as `act` leaves it on the partner)."""
        lagging, saturated = self.lagging[rows].tolist(), self.saturated[rows].tolist()
        behind, aside, arm = self.behind[rows].tolist(), self.aside[rows].tolist(), self.arm_force[rows].tolist()
        for k, row in enumerate(rows):
            h = self.partners[row]
            h.lagging, h.saturated, h.behind, h.aside, h.arm_force = lagging[k], saturated[k], behind[k], aside[k], arm[k]

    def sync(self) -> None:
        """Every partner takes its per-step state (done before partners leave the batch)."""
        self._give(list(range(len(self.partners))))

    def keep(self, keep: np.ndarray) -> None:
        """Only the partners where `keep` is True stay; the others take their state and leave."""
        gone = np.flatnonzero(~keep).tolist()
        if gone:
            self._give(gone)
        for name in _FIELDS:
            setattr(self, name, getattr(self, name)[keep])
        self.partners = [h for h, k in zip(self.partners, keep.tolist()) if k]

    # ---- the 500 Hz step ----
    def act(self, t: float, hx, hy, yaw, c, s, hvx, hvy, wz, on_error) -> np.ndarray:
        """`HumanPartner.act` of every partner, as (n, 3) wrenches: handle pose (hx, hy, yaw) and
        twist (hvx, hvy, wz) as the plant passes them, c and s the yaw's `math.cos` and `math.sin`.
        A partner that raises is reported as `on_error(row, exc)` and pushes nothing this step."""
        with np.errstate(all="ignore"):  # NaN and division by zero propagate as in the scalar act
            return self._act(t, hx, hy, yaw, c, s, hvx, hvy, wz, on_error)

    def _act(self, t, hx, hy, yaw, c, s, hvx, hvy, wz, on_error) -> np.ndarray:
        n = len(self.partners)
        failed = []
        active = None  # every partner has grasped
        if self.waiting.any():
            grasping = self.waiting & (t >= self.grasp_t)
            for row in np.flatnonzero(grasping).tolist():
                h = self.partners[row]
                try:
                    h._grasp(t, Pose(float(hx[row]), float(hy[row]), float(yaw[row])))
                except Exception as exc:  # noqa: BLE001 - this partner fails, the others go on
                    on_error(row, exc)
                    failed.append(row)
                self.next_look[row] = h.next_look
            self.waiting = self.waiting & ~grasping
            if self.waiting.any():
                active = ~self.waiting
        L = self.L
        cx = hx + c * L
        cy = hy + s * L
        vx = hvx - wz * s * L
        vy = hvy + wz * c * L

        due = t >= self.next_look
        if active is not None:
            due &= active
        if due.any():
            rows = [row for row in np.flatnonzero(due).tolist() if row not in failed]
            self._give(rows)
            cxl, cyl, vxl, vyl = cx[rows].tolist(), cy[rows].tolist(), vx[rows].tolist(), vy[rows].tolist()
            fxl, fyl = self.felt_x[rows].tolist(), self.felt_y[rows].tolist()
            for k, row in enumerate(rows):
                h = self.partners[row]
                h.next_look += h.look_dt
                self.next_look[row] = h.next_look
                try:
                    h._look(t, cxl[k], cyl[k], vxl[k], vyl[k], fxl[k], fyl[k])
                except Exception as exc:  # noqa: BLE001
                    on_error(row, exc)
                    failed.append(row)
                    continue
                self._take_plan(row)

        # The arm: the impedance about the plan (MinJerk.at), or the light drag without one.
        has = self.has_path
        fd = self.follow_damping
        fx = -fd * vx
        fy = -fd * vy
        planned = has.any()
        if planned:
            x0, y0, pdx, pdy, wx, wy, T = self.x0, self.y0, self.dx, self.dy, self.wx, self.wy, self.T
            tau = (t - self.t0) / T
            t2 = tau * tau
            sp = t2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
            ds = t2 * (30.0 + tau * (-60.0 + 30.0 * tau))
            r = tau + t2 * tau * (-6.0 + tau * (8.0 - 3.0 * tau))
            dr = 1.0 + t2 * (-18.0 + tau * (32.0 - 15.0 * tau))
            before, after = tau <= 0.0, tau >= 1.0
            ex_, ey_ = self.end_x, self.end_y
            tx = np.where(before, x0, np.where(after, ex_, x0 + pdx * sp + wx * r))
            ty = np.where(before, y0, np.where(after, ey_, y0 + pdy * sp + wy * r))
            tvx = np.where(before, wx / T, np.where(after, 0.0, (pdx * ds + wx * dr) / T))
            tvy = np.where(before, wy / T, np.where(after, 0.0, (pdy * ds + wy * dr) / T))
            k_, b_ = self.stiffness, self.damping
            fx = np.where(has, k_ * (tx - cx) + b_ * (tvx - vx), fx)
            fy = np.where(has, k_ * (ty - cy) + b_ * (tvy - vy), fy)
        magnitude = _hypot(fx, fy)
        limit = self.limit
        saturated = magnitude > limit
        if planned:
            lagging = saturated & has & (fx * (ex_ - cx) + fy * (ey_ - cy) > 0.0)
        else:
            lagging = np.zeros(n, dtype=bool)
        if saturated.any():
            k = limit / magnitude
            fx = np.where(saturated, fx * k, fx)
            fy = np.where(saturated, fy * k, fy)
            magnitude = np.where(saturated, limit, magnitude)
        behind, aside = self.behind, self.aside
        if planned:  # the tray's lag behind the plan toward the goal, m (< 0: ahead of it)
            gdx, gdy = ex_ - cx, ey_ - cy
            d = _hypot(gdx, gdy)
            ex, ey = tx - cx, ty - cy
            far = d > 1e-9
            update = has if active is None else has & active
            behind = np.where(update, np.where(far, (ex * gdx + ey * gdy) / d, 0.0), behind)
            aside = np.where(update, np.where(far, np.abs(ex * gdy - ey * gdx) / d, 0.0), aside)
        pushing = (self.push > 0.0) & has
        if pushing.any():  # resisted: push harder toward one's goal, never past the ceiling
            rows = np.flatnonzero(pushing)
            px, py = cx[rows], cy[rows]
            dx, dy = self.lead_x[rows] - px, self.lead_y[rows] - py
            d = _hypot(dx, dy)
            lag = behind[rows]
            cap = self.stiffness[rows] * _hypot(np.where(0.0 > lag, 0.0, lag), aside[rows])
            own = self.push[rows]
            push = np.where(cap < own, cap, own)  # min(self.push, cap)
            on = push > 0.0
            fxr = np.where(on, fx[rows] + push * dx / d, fx[rows])
            fyr = np.where(on, fy[rows] + push * dy / d, fy[rows])
            mr = np.where(on, _hypot(fxr, fyr), magnitude[rows])
            ceiling = self.limit_max[rows]
            over = on & (mr > ceiling)
            kr = ceiling / mr
            fx, fy, magnitude = fx.copy(), fy.copy(), magnitude.copy()
            fx[rows] = np.where(over, fxr * kr, fxr)
            fy[rows] = np.where(over, fyr * kr, fyr)
            magnitude[rows] = np.where(over, ceiling, mr)
        if active is None:
            self.lagging, self.saturated, self.arm_force = lagging, saturated, magnitude
        else:
            self.lagging = np.where(active, lagging, self.lagging)
            self.saturated = np.where(active, saturated, self.saturated)
            self.arm_force = np.where(active, magnitude, self.arm_force)
        self.behind, self.aside = behind, aside

        # What bodies add: the grasp's internal force along the tray, the gait's ripple along the motion.
        g = self.grasp_along
        fx = fx + g * c
        fy = fy + g * s
        speed = _hypot(vx, vy)
        walking = (speed > self.walking_speed) & (speed > 1e-9)
        if walking.any():
            rows = np.flatnonzero(walking)
            phase = (self.gait_omega[rows] * t + self.gait_phase[rows]).tolist()
            ripple = self.gait_amplitude[rows] * np.fromiter(map(math.sin, phase), float, len(phase)) / speed[rows]
            fx[rows] += ripple * vx[rows]
            fy[rows] += ripple * vy[rows]
        tz = self.wrist_stiffness * yaw - self.wrist_damping * wz
        out = np.column_stack([fx, fy, tz])
        if active is not None:
            out[~active] = 0.0
        if failed:
            out[failed] = 0.0
        self.felt_x, self.felt_y = -out[:, 0], -out[:, 1]
        return out
