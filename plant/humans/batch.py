"""Many simulated humans acting together: `HumanPartner.act` over the trial axis.

The lock-step plant (`plant.trays.TrayBatch`) calls `HumanBatch.act` once per 500 Hz period for
every running trial whose partner is a plain `HumanPartner`. What `act` does every step -- the
hand's point on the tray, the minimum-jerk target (`MinJerk.at`), the impedance about it or the
follower's drag, the comfortable limit, the tray's lag behind the plan, the escalated push and
its ceiling, the grasp's internal force, the gait's ripple, the wrist -- is numpy arrays over the
trials, operation for operation in `act`'s order. The looks at `perception_rate` (perception and
decisions, `HumanPartner._look`) are arrays too (looks.py), but for a look that decides
something, and the grasp, which stay each partner's own Python: before it the partner gets what
the last steps computed (`lagging`, `saturated`, `behind`, `aside`, `arm_force`) and its
look-state, after it the arrays take what the decision changed (plan, push, mode...). So a
partner ends in the state it ends in alone, events and all.

Only + - * / sqrt and comparisons are done on arrays (exact per element, whatever the batch); the
norms are square roots of sums of squares, as `act` has them, and the ripple's sine is
`math.sin`, element by element (numpy's sin need not give libm's bits). Python's `min`/`max` are
`where`s (they differ from numpy's on NaN). The yaw's cos and sin come from the caller, computed
by `math.cos` and `math.sin` of the same yaw.
"""

from __future__ import annotations

import math

import numpy as np

from ..protocol import Pose
from .looks import BatchLooks
from .model import _TWO_PI, LOOK_SLACK, HumanPartner

_ACT = HumanPartner.act  # the scalar act these arrays reproduce


def batchable(partner) -> bool:
    """A partner `HumanBatch` can act for: a `HumanPartner` whose `act` is the model's own (not a
    subclass's, not patched)."""
    return type(partner) is HumanPartner and HumanPartner.act is _ACT and "act" not in vars(partner)


# Arrays over the partners, filtered together by `keep`; pairs (x, y) are (n, 2).
_FIELDS = ("L", "stiffness", "damping", "neg_follow_damping", "walking_speed", "gait_amplitude", "gait_omega",
           "gait_phase", "neg_wrist_stiffness", "wrist_damping", "limit", "limit_max", "grasp_along", "grasp_t",
           "lead", "look_dt", "waiting", "next_look", "n_looks", "has_path", "t0", "T", "p0", "span", "w", "end",
           "lagging", "saturated", "behind", "aside", "arm_force", "felt")


def _col(values, dtype=float) -> np.ndarray:
    return np.array(list(values), dtype=dtype)


class HumanBatch:
    """`HumanPartner`s (already `reset`) acting as one; row i is `partners[i]`."""

    def __init__(self, partners: list[HumanPartner]):
        self.partners = list(partners)
        ps = self.partners
        par = [h.params for h in ps]
        n = len(ps)
        self.L = _col(h.handle_offset for h in ps)[:, None]
        self.stiffness = _col(p.stiffness for p in par)
        self.damping = _col(p.damping for p in par)
        self.neg_follow_damping = _col(-p.follow_damping for p in par)[:, None]  # act's `-b * v` is (-b) v
        self.walking_speed = _col(p.walking_speed for p in par)
        self.gait_amplitude = _col(p.gait_amplitude for p in par)
        self.gait_omega = _col(_TWO_PI * p.gait_frequency for p in par)  # act's `_TWO_PI * f * t` is (2 pi f) t
        self.gait_phase = _col(h.gait_phase for h in ps)
        self.neg_wrist_stiffness = _col(-p.wrist_stiffness for p in par)  # act's `-k * yaw` is (-k) yaw
        self.wrist_damping = _col(p.wrist_damping for p in par)
        self.limit = _col(h.limit for h in ps)
        self.limit_max = _col(h.limit_max for h in ps)
        self.grasp_along = _col(h.grasp_along for h in ps)[:, None]
        self.grasp_t = _col(h.grasp_t for h in ps)
        self.lead = np.array([h.goals[h.lead_goal] if h.lead_goal is not None else (math.nan, math.nan) for h in ps],
                             dtype=float).reshape(n, 2)
        self.look_dt = _col(h.look_dt for h in ps)
        self.waiting = _col((h.mode == "wait" for h in ps), bool)
        self.next_look = _col(h.next_look for h in ps)
        self.n_looks = _col((h.n_looks for h in ps), np.int64)
        self.has_path = np.zeros(n, dtype=bool)
        self.t0, self.T = np.zeros(n), np.ones(n)
        self.p0, self.span, self.w, self.end = (np.zeros((n, 2)) for _ in range(4))
        self.paths = [None] * n  # the plan each row's arrays hold
        self.lagging = _col((h.lagging for h in ps), bool)
        self.saturated = _col((h.saturated for h in ps), bool)
        self.behind = _col(h.behind for h in ps)
        self.aside = _col(h.aside for h in ps)
        self.arm_force = _col(h.arm_force for h in ps)
        self.felt = np.zeros((n, 3))  # what each hand feels: the reaction to its last push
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
        self.t0[row], self.T[row] = path.t0, path.duration
        self.p0[row] = path.x0, path.y0
        self.span[row] = path.dx, path.dy
        self.w[row] = path.wx, path.wy
        self.end[row] = path.end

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
        for name in _FIELDS:
            setattr(self, name, np.concatenate([getattr(self, name), getattr(other, name)]))
        self.looking.extend(other.looking)
        self.partners.extend(other.partners)
        self.paths.extend(other.paths)

    def sync(self) -> None:
        """Every partner takes its state (done before partners leave the batch)."""
        self._give(list(range(len(self.partners))), noise=True)

    def keep(self, keep: np.ndarray) -> None:
        """Only the partners where `keep` is True stay; the others take their state and leave."""
        gone = np.flatnonzero(~keep).tolist()
        if gone:
            self._give(gone, noise=True)
        for name in _FIELDS:
            setattr(self, name, getattr(self, name)[keep])
        self.looking.keep(keep)
        kept = keep.tolist()
        self.partners = [h for h, k in zip(self.partners, kept) if k]
        self.paths = [p for p, k in zip(self.paths, kept) if k]

    # ---- the 500 Hz step ----
    def act(self, t: float, handle, yaw, cs, handle_v, wz, on_error) -> np.ndarray:
        """`HumanPartner.act` of every partner, as (n, 3) wrenches: handle position (n, 2), yaw and
        velocity (n, 2), wz, as the plant passes them; cs the yaw's `math.cos` and `math.sin` (n, 2).
        A partner that raises is reported as `on_error(row, exc)` and pushes nothing this step."""
        with np.errstate(all="ignore"):  # NaN and division by zero propagate as in the scalar act
            t = np.broadcast_to(np.asarray(t, dtype=float), (len(self.partners),))  # each partner's own clock
            return self._act(t, handle, yaw, cs, handle_v, wz, on_error)

    def _look(self, t, rows, C, V, failed, on_error) -> None:
        """The due partners' looks (`HumanPartner._look`): as arrays (looks.py), but for the looks
        that decide something, which each partner's own `_react` finishes from the state the
        arrays hand it; the arrays then take back its plan and look-state."""
        sel = slice(None) if len(rows) == len(self.partners) else rows  # every partner (they look together): views
        n_looks = self.n_looks[sel] = self.n_looks[sel] + 1
        self.next_look[sel] = n_looks * self.look_dt[sel] - LOOK_SLACK  # each partner's `n_looks * look_dt - LOOK_SLACK`
        looking = self.looking
        hand = (self.look_dt[sel], self.behind[sel], self.saturated[sel], self.lagging[sel], self.arm_force[sel])
        deciding = looking.look(t[sel], rows, C[sel], V[sel], self.felt[sel, 0:2], hand).tolist()
        if not deciding:
            return
        self._give(deciding)
        partners, paths = self.partners, self.paths
        for row in deciding:
            h = partners[row]
            (cx, cy), (vx, vy) = C[row].tolist(), V[row].tolist()
            try:
                h._react(float(t[row]), h.perception.reading, cx, cy, vx, vy)
            except Exception as exc:  # noqa: BLE001 - this partner fails, the others go on
                on_error(row, exc)
                failed.append(row)
                continue
            looking.load(row)
            if h.path is not paths[row]:
                self._take_plan(row)

    def _act(self, t, handle, yaw, cs, handle_v, wz, on_error) -> np.ndarray:
        n = len(self.partners)
        failed = []
        active = None  # None: every partner has grasped
        if np.count_nonzero(self.waiting):
            grasping = self.waiting & (t >= self.grasp_t)
            for row in np.flatnonzero(grasping).tolist():
                h = self.partners[row]
                try:
                    h._grasp(float(t[row]), Pose(float(handle[row, 0]), float(handle[row, 1]), float(yaw[row])))
                except Exception as exc:  # noqa: BLE001
                    on_error(row, exc)
                    failed.append(row)
                self.next_look[row], self.n_looks[row] = h.next_look, h.n_looks
                self.looking.load(row)
            self.waiting = self.waiting & ~grasping
            if np.count_nonzero(self.waiting):
                active = ~self.waiting
        L = self.L
        C = handle + cs * L  # the hand's point on the tray: cx = x + c L, cy = y + s L
        # vx - wz s L, vy + wz c L: the same bits as adding wz (-s) L and wz c L
        V = handle_v + wz[:, None] * cs[:, ::-1] * _SIGNS * L

        due = t >= self.next_look
        if active is not None:
            due &= active
        if failed:
            due[failed] = False
        if np.count_nonzero(due):
            self._look(t, np.flatnonzero(due), C, V, failed, on_error)

        # The arm: the impedance about the plan (MinJerk.at), or the light drag without one.
        has = self.has_path
        F = self.neg_follow_damping * V
        planned = bool(np.count_nonzero(has))
        if planned:
            T = self.T
            tau = (t - self.t0) / T
            # MinJerk.at's four polynomials side by side, (n, 2, 2): [[s, ds], [r, dr]] before the
            # leading t^3 or t^2; `8 - 3 tau` is 8 + (-3) tau, the same bits.
            tau4 = tau[:, None, None]
            inner = _POLY[2] + tau4 * (_POLY[1] + _POLY[0] * tau4)
            powers = np.empty((n, 1, 2))
            t2 = powers[:, 0, 1] = tau * tau
            powers[:, 0, 0] = t2 * tau
            terms = inner * powers
            sp, ds = terms[:, 0, 0], terms[:, 0, 1]
            r, dr = tau + terms[:, 1, 0], 1.0 + terms[:, 1, 1]
            p0, span, w, end = self.p0, self.span, self.w, self.end
            target = p0 + span * sp[:, None] + w * r[:, None]
            target_v = (span * ds[:, None] + w * dr[:, None]) / T[:, None]
            before, after = tau <= 0.0, tau >= 1.0
            if np.count_nonzero(before):
                b = before[:, None]
                target, target_v = np.where(b, p0, target), np.where(b, w / T[:, None], target_v)
            if np.count_nonzero(after):
                a = after[:, None]
                target, target_v = np.where(a, end, target), np.where(a, 0.0, target_v)
            spring = self.stiffness[:, None] * (target - C) + self.damping[:, None] * (target_v - V)
            F = np.where(has[:, None], spring, F) if np.count_nonzero(has) < n else spring
        magnitude = np.sqrt(F[:, 0] * F[:, 0] + F[:, 1] * F[:, 1])
        limit = self.limit
        saturated = magnitude > limit
        if planned:
            G = end - C  # toward the plan's end
            FG = F * G
            lagging = saturated & has & (FG[:, 0] + FG[:, 1] > 0.0)
        else:
            lagging = np.zeros(n, dtype=bool)
        if np.count_nonzero(saturated):
            sat = saturated[:, None]
            F = np.where(sat, F * (limit / magnitude)[:, None], F)
            magnitude = np.where(saturated, limit, magnitude)
        behind, aside = self.behind, self.aside
        if planned:  # the tray's lag behind the plan toward the goal, m (< 0: ahead of it)
            d = np.sqrt(G[:, 0] * G[:, 0] + G[:, 1] * G[:, 1])
            E = target - C
            EG = E * G
            EGx = E * G[:, ::-1]
            far = d > 1e-9
            along = np.where(far, (EG[:, 0] + EG[:, 1]) / d, 0.0)
            across = np.where(far, np.abs(EGx[:, 0] - EGx[:, 1]) / d, 0.0)
            update = has if active is None else has & active
            if np.count_nonzero(update) == n:
                behind, aside = along, across
            else:
                behind, aside = np.where(update, along, behind), np.where(update, across, aside)
        pushing = (self.looking.push > 0.0) & has
        if np.count_nonzero(pushing):  # resisted: push harder toward one's goal, never past the ceiling
            F, magnitude = self._pushed(pushing, C, F, magnitude, behind, aside)
        if active is None:
            self.lagging, self.saturated, self.arm_force = lagging, saturated, magnitude
        else:
            self.lagging = np.where(active, lagging, self.lagging)
            self.saturated = np.where(active, saturated, self.saturated)
            self.arm_force = np.where(active, magnitude, self.arm_force)
        self.behind, self.aside = behind, aside

        # What bodies add: the grasp's internal force along the tray, the gait's ripple along the motion.
        out = np.empty((n, 3))
        out[:, 0:2] = F + self.grasp_along * cs
        speed = np.sqrt(V[:, 0] * V[:, 0] + V[:, 1] * V[:, 1])
        walking = (speed > self.walking_speed) & (speed > 1e-9)
        if np.count_nonzero(walking):
            rows = np.flatnonzero(walking)
            phase = (self.gait_omega[rows] * t[rows] + self.gait_phase[rows]).tolist()
            ripple = self.gait_amplitude[rows] * np.fromiter(map(math.sin, phase), float, len(phase)) / speed[rows]
            out[rows, 0:2] += ripple[:, None] * V[rows]
        out[:, 2] = self.neg_wrist_stiffness * yaw - self.wrist_damping * wz
        if active is not None:
            out[~active] = 0.0
        if failed:
            out[failed] = 0.0
        self.felt = -out
        return out

    def _pushed(self, pushing, C, F, magnitude, behind, aside):
        """The escalated push of the partners where `pushing` added (as `act`): toward its own goal,
        no more than the stiffness asks for the lag behind and off the plan, the whole under
        `limit_max`. Computed for every row (cheaper than gathering the few), taken where pushing."""
        D = self.lead - C
        d = np.sqrt(D[:, 0] * D[:, 0] + D[:, 1] * D[:, 1])
        lag = np.where(0.0 > behind, 0.0, behind)  # max(behind, 0.0)
        cap = self.stiffness * np.sqrt(lag * lag + aside * aside)
        own = self.looking.push
        push = np.where(cap < own, cap, own)  # min(self.push, cap)
        on = pushing & (push > 0.0)
        Fp = F + push[:, None] * D / d[:, None]
        mp = np.sqrt(Fp[:, 0] * Fp[:, 0] + Fp[:, 1] * Fp[:, 1])
        ceiling = self.limit_max
        over = on & (mp > ceiling)
        Fp = np.where(over[:, None], Fp * (ceiling / mp)[:, None], Fp)
        return np.where(on[:, None], Fp, F), np.where(on, np.where(over, ceiling, mp), magnitude)


_SIGNS = np.array([-1.0, 1.0])
# s = t^3 (10 + t (-15 + 6 t)), ds = t^2 (30 + t (-60 + 30 t)), r = t + t^3 (-6 + t (8 - 3 t)),
# dr = 1 + t^2 (-18 + t (32 - 15 t)): the coefficients of t^2, t and 1 inside, as [[s, ds], [r, dr]]
_POLY = np.array([[[6.0, 30.0], [-3.0, -15.0]], [[-15.0, -60.0], [8.0, 32.0]], [[10.0, 30.0], [-6.0, -18.0]]])
