"""Many simulated humans looking together: `HumanPartner._look` over the partners due to look.

A look is the perception's update (`Perception.update`: the noisy perceived partner force,
low-passed, read as a goal, accumulated as evidence) and what it decides (`HumanPartner._react`).
The update is done here as arrays for every partner due. Most looks decide nothing new: a leading
partner's escalated push grows or is let go, a soft one's patience runs, and that too is done here
as arrays. A look that may change more than that -- a pending decision falling due, the move's
onset, a re-timed plan, the escalation starting or stopping, giving up, perceiving the partner,
taking the initiative -- is the partner's own Python (`_react`), from the state these arrays hand
it, and the arrays take back what it changed. So each partner ends as it ends looking alone.

While a partner is in the batch these arrays own its perception (force, reading, evidence, quiet
time, noise stream) and its escalation's running state (`last_conflict`, `last_resisted`, `push`,
`resisted_time`); `store` hands them back to the partner object.

The perception's rules (the reading's goal pick, the evidence's vote, the perceived goal) and the
leading partner's (its escalation and patience, when a move is re-timed) are the laws perception.py
and model.py run on one partner's floats, here on arrays over the partners.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import columns
from ..columns import column
from ..pool import BlockPool
from ..kernel import ARRAYS
from .model import leading, resisted_for, retime_due
from .perception import _COS_READ, _NOISE_BLOCK, felt_partner, first_reached, goal_cosine, pick, quiet_for, vote

MODES = ("wait", "hold", "lead", "follow", "help")
_HOLD, _LEAD, _FOLLOW, _HELP = 1, 2, 3, 4


@dataclass(slots=True, eq=False, repr=False)
class LookArrays:
    """Each batched partner's look-state, one column per partner (the last axis), row i `partners[i]`;
    joined and kept together (plant/columns.py)."""
    mode: np.ndarray  # its mode, an index into MODES
    soft: np.ndarray  # its commitment is soft
    lead_goal: np.ndarray  # the goal it leads to (-1: none)
    adopted: np.ndarray  # the partner's goal it adopted (-1: none)
    pending_t: np.ndarray  # when its pending decision acts (inf: none)
    onset_t: np.ndarray  # when it starts to move, s
    escalating: np.ndarray  # its push is escalating
    release_rate: np.ndarray  # letting go of the escalated push, N/s
    planned_t: np.ndarray  # when the current plan was made, s
    last_conflict: np.ndarray  # the last reading of the partner heading elsewhere, s
    last_resisted: np.ndarray  # the last time it was resisted, s
    push: np.ndarray  # the escalated push toward its goal on top of the spring-damper, N
    resisted_time: np.ndarray  # how long it has been resisted (soft's patience), s
    reaction_time: np.ndarray  # a decision to the hand acting on it, s
    escalation_rate: np.ndarray  # the escalated push's growth while resisted, N/s
    release_time: np.ndarray  # no longer resisted, the push is let go over this, s
    limit_max: np.ndarray  # the whole hand force's ceiling, escalation included, N
    patience_time: np.ndarray  # soft: persistent resistance before giving up, s
    patience_force: np.ndarray  # soft: its own push that makes it give up at once, N
    initiative_after: np.ndarray  # a follower left without a lead this long takes initiative, s
    damping: np.ndarray  # what it believes moving the partner costs, N s/m
    sigma: np.ndarray  # the std dev of the noise on the perceived partner force, N
    gain: np.ndarray  # the low-pass's gain per look (Perception.update's `a = dt / tau`, at most 1)
    decisive: np.ndarray  # the perceived force below which it reads no intent, N
    perceive_time: np.ndarray  # the consistent evidence it needs to decide the partner's goal, s
    goal_x: np.ndarray  # (G, n): the goals, x
    goal_y: np.ndarray  # (G, n): and y
    px: np.ndarray  # the low-passed perceived partner force, F_x
    py: np.ndarray  # F_y
    evidence: np.ndarray  # (G, n): the evidence for each goal, s
    quiet_time: np.ndarray  # since the last decisive reading, s
    reading: np.ndarray  # the goal the last look read (-1: none)
    slot: np.ndarray  # its block of noise in `pool`
    noise_i: np.ndarray  # the next draw's index in it (_NOISE_BLOCK: used up)


class BatchLooks(LookArrays):
    """The look-state of `partners` (already `reset`), row i `partners[i]`."""

    def __init__(self, partners: list):
        n = len(partners)
        goals = {len(h.goals) for h in partners}
        if len(goals) > 1:
            raise ValueError("a human batch needs partners with the same number of goals")
        self.G = goals.pop() if goals else 0
        self.mode = np.zeros(n, dtype=np.int64)
        self.soft = column((h.commitment == "soft" for h in partners), bool)
        self.lead_goal = column((-1 if h.lead_goal is None else h.lead_goal for h in partners), np.int64)
        par = [h.params for h in partners]
        self.reaction_time = column(p.reaction_time for p in par)
        self.escalation_rate = column(p.escalation_rate for p in par)
        self.release_time = column(p.release_time for p in par)
        self.limit_max = column(h.limit_max for h in partners)
        self.patience_time = column(p.patience_time for p in par)
        self.patience_force = column(p.patience_force for p in par)
        self.initiative_after = column(p.initiative_after for p in par)
        perceptions = [h.perception for h in partners]
        self.damping = column(q.partner_damping for q in perceptions)
        self.sigma = column(q.noise_std for q in perceptions)
        # Perception.update's `a = dt / tau`, at most 1, with dt the look period
        a = column(h.look_dt for h in partners) / column(q.tau for q in perceptions)
        self.gain = np.where(a > 1.0, 1.0, a)
        self.decisive = column(q.decisive_force for q in perceptions)
        self.perceive_time = column(q.perceive_time for q in perceptions)
        goals = np.array([q.goals for q in perceptions], dtype=float).reshape(n, self.G, 2)
        self.goal_x, self.goal_y = goals[:, :, 0].T.copy(), goals[:, :, 1].T.copy()
        self.adopted, self.reading = np.full(n, -1, dtype=np.int64), np.full(n, -1, dtype=np.int64)
        (self.pending_t, self.onset_t, self.release_rate, self.planned_t, self.last_conflict, self.last_resisted, self.push,
         self.resisted_time, self.px, self.py, self.quiet_time) = (np.zeros(n) for _ in range(11))
        self.escalating = np.zeros(n, dtype=bool)
        self.evidence = np.zeros((self.G, n))
        self.pool = BlockPool((_NOISE_BLOCK,))  # each partner's block of noise, by slot
        self.slot = self.pool.take(n)
        self.noise_i = np.zeros(n, dtype=np.int64)
        self.partners = list(partners)
        for row in range(n):
            self._load_noise(row, partners[row])
            self.load(row)

    def _load_noise(self, row: int, h) -> None:
        noise = h.noise
        if len(noise.buffer) == _NOISE_BLOCK:
            self.pool.blocks[self.slot[row]] = noise.buffer
            self.noise_i[row] = noise.i
        else:  # none drawn yet: the next draw fetches a block, as Noise.next does
            self.noise_i[row] = _NOISE_BLOCK

    # ---- arrays <-> partners ----
    def load(self, row: int) -> None:
        """The arrays take partner `row`'s look-state (after its own Python changed it)."""
        h = self.partners[row]
        q = h.perception
        self.mode[row] = MODES.index(h.mode)
        self.adopted[row] = -1 if h.adopted is None else h.adopted
        self.pending_t[row] = np.inf if h.pending is None else h.pending[0]
        self.onset_t[row] = h.onset_t
        self.escalating[row] = h.escalating
        self.release_rate[row] = h.release_rate
        self.planned_t[row] = h.planned_t
        self.last_conflict[row] = h.last_conflict
        self.last_resisted[row] = h.last_resisted
        self.push[row] = h.push
        self.resisted_time[row] = h.resisted_time
        self.px[row], self.py[row] = q.px, q.py
        self.evidence[:, row] = q.evidence
        self.quiet_time[row] = q.quiet_time
        self.reading[row] = -1 if q.reading is None else q.reading

    def store(self, rows, noise: bool = False) -> None:
        """Partners `rows` take the look-state the arrays own (with their noise streams if `noise`)."""
        rows = list(rows)
        if not rows:
            return
        idx = np.array(rows, dtype=np.int64)
        columns = zip(self.last_conflict[idx].tolist(), self.last_resisted[idx].tolist(), self.push[idx].tolist(),
                      self.resisted_time[idx].tolist(), self.px[idx].tolist(), self.py[idx].tolist(),
                      self.evidence[:, idx].T.tolist(), self.quiet_time[idx].tolist(), self.reading[idx].tolist())
        for row, (lc, lr, push, rt, px, py, evidence, quiet, reading) in zip(rows, columns):
            h = self.partners[row]
            h.last_conflict, h.last_resisted, h.push, h.resisted_time = lc, lr, push, rt
            q = h.perception
            q.px, q.py, q.evidence, q.quiet_time = px, py, evidence, quiet
            q.reading = None if reading < 0 else reading
            if noise:
                i = int(self.noise_i[row])
                if i < _NOISE_BLOCK:
                    h.noise.buffer, h.noise.i = self.pool.blocks[self.slot[row]].tolist(), i
                else:  # used up (or never drawn): its next draw fetches a block
                    h.noise.buffer, h.noise.i = [], 0

    def extend(self, other: "BatchLooks") -> None:
        """`other`'s partners join as the last rows (their noise blocks into free pool rows)."""
        if not self.partners:  # an empty batch takes the joiners' number of goals
            self.G = other.G
            self.evidence, self.goal_x, self.goal_y = (np.zeros((self.G, 0)) for _ in range(3))
        elif other.partners and other.G != self.G:
            raise ValueError("a human batch needs partners with the same number of goals")
        slots = self.pool.take(len(other.partners))
        self.pool.blocks[slots] = other.pool.blocks[other.slot]
        other.slot = slots
        columns.join(self, other)
        self.partners.extend(other.partners)

    def keep(self, keep: np.ndarray) -> None:
        """Only the partners where `keep` is True stay (call `store` for the others first)."""
        self.pool.give(self.slot[~keep])
        kept = np.flatnonzero(keep)
        columns.keep(self, kept)
        self.partners = [self.partners[i] for i in kept.tolist()]

    # ---- a look ----
    def look(self, t, rows, cx, cy, vx, vy, felt_x, felt_y, hand) -> np.ndarray:
        """The looks of partners `rows` (an index array; t, the hands' points (cx, cy) and velocities
        (vx, vy), what they feel (felt_x, felt_y) and `hand` theirs): perception,
        and whatever needs no Python. `hand` is what the last steps left: (look_dt, behind, saturated,
        lagging, arm_force). Returns the rows whose look the partner's own `_react` must finish."""
        dt, behind, saturated, lagging, arm_force = hand
        sel = slice(None) if len(rows) == len(self.mode) else rows  # every partner (they look together): views, not copies
        reading = self._perceive(rows, sel, dt, cx, cy, vx, vy, felt_x, felt_y)
        mode = self.mode[sel]
        pending = self.pending_t[sel] < np.inf
        python = pending & (t >= self.pending_t[sel])
        idle = ~pending
        python |= idle & (mode == _HOLD) & (t >= self.onset_t[sel])
        rt = self.reaction_time[sel]
        planned_t = self.planned_t[sel]

        def retimes(goal):  # where HumanPartner._retime would re-plan for `goal`
            return retime_due(t, planned_t, rt, saturated, reading, goal, behind, ARRAYS)

        leads = idle & (mode == _LEAD)
        if np.count_nonzero(leads):
            python |= self._lead(rows, sel, t, dt, reading, leads, rt, retimes, lagging, arm_force)
        following = idle & (mode == _FOLLOW)
        helping = idle & (mode == _HELP)
        if np.count_nonzero(following) or np.count_nonzero(helping):
            perceived, evidence, perceive_time = np.full(len(rows), -1), self.evidence[:, sel], self.perceive_time[sel]
            for g in range(self.G):  # Perception.perceived
                perceived = first_reached(perceived, g, evidence[g], perceive_time, ARRAYS)
            python |= following & ((perceived >= 0) | (self.quiet_time[sel] >= self.initiative_after[sel]))
            adopted = self.adopted[sel]
            other = (perceived >= 0) & (perceived != adopted)
            python |= helping & (other | retimes(adopted))
        return rows[python]

    def _lead(self, rows, sel, t, dt, reading, lead, rt, retimes, lagging, arm_force) -> np.ndarray:
        """HumanPartner._while_leading for the leading `rows`: its arithmetic done where nothing else
        happens; returns where something else would (re-timing, the escalation's start or stop,
        giving up)."""
        goal, escalating = self.lead_goal[sel], self.escalating[sel]
        recent, resisted, released, last_conflict, last_resisted, _, push = leading(
            t, dt, reading, goal, self.last_conflict[sel], self.last_resisted[sel], lagging, escalating, self.push[sel],
            self.release_rate[sel], rt, self.escalation_rate[sel], self.release_time[sel], self.limit_max[sel], ARRAYS)
        python = ~recent & retimes(goal)
        python |= resisted & ~escalating  # the escalation starts
        python |= released & escalating  # or stops (its release rate set)
        soft = self.soft[sel]
        resisted_time = np.where(soft, resisted_for(self.resisted_time[sel], resisted, dt, ARRAYS), self.resisted_time[sel])
        python |= soft & ((resisted_time >= self.patience_time[sel]) | (arm_force >= self.patience_force[sel]))
        quiet = lead & ~python
        commit = rows[quiet]
        self.last_conflict[commit] = last_conflict[quiet]
        self.last_resisted[commit] = last_resisted[quiet]
        self.push[commit] = push[quiet]
        self.resisted_time[commit] = resisted_time[quiet]
        return lead & python

    def _draws(self, rows, sel):
        """Each partner's next two standard normals (Noise.next twice), its block refilled from its
        own Generator when used up."""
        i = self.noise_i[sel]
        slot = self.slot[sel]
        blocks = self.pool.blocks
        ending = i >= _NOISE_BLOCK - 1
        if not np.count_nonzero(ending):
            n0, n1 = blocks[slot, i], blocks[slot, i + 1]
            self.noise_i[sel] = i + 2  # (after the reads: `i` may be a view of noise_i)
            return n0, n1
        # Some blocks end within these two draws: those partners draw one at a time, the others as above.
        n0, n1 = blocks[slot, np.where(ending, 0, i)], blocks[slot, np.where(ending, 0, i + 1)]
        for k in np.flatnonzero(ending).tolist():
            row = int(rows[k])
            s, j = int(slot[k]), int(i[k])
            for draws in (n0, n1):
                if j >= _NOISE_BLOCK:
                    blocks[s] = self.partners[row].rng.standard_normal(_NOISE_BLOCK)
                    j = 0
                draws[k] = blocks[s, j]
                j += 1
            i[k] = j - 2  # (+ 2 below)
        self.noise_i[sel] = i + 2
        return n0, n1

    def _perceive(self, rows, sel, dt, cx, cy, vx, vy, felt_x, felt_y) -> np.ndarray:
        """Perception.update of partners `rows`: their readings (-1: none)."""
        n0, n1 = self._draws(rows, sel)
        sigma, damping, gain = self.sigma[sel], self.damping[sel], self.gain[sel]
        px = felt_partner(self.px[sel], damping, vx, felt_x, sigma, n0, gain)
        py = felt_partner(self.py[sel], damping, vy, felt_y, sigma, n1, gain)
        self.px[sel], self.py[sel] = px, py
        # Perception.read: the goal the force points at best, within the reading cone, if decisive
        magnitude = np.sqrt(px * px + py * py)
        near, cos = goal_cosine(px, py, magnitude, self.goal_x[:, sel], self.goal_y[:, sel], cx, cy, ARRAYS)  # (G, rows)
        best, best_cos = np.full(len(px), -1), np.full(len(px), _COS_READ)
        for g in range(self.G):
            best, best_cos = pick(best, best_cos, g, near[g], cos[g], ARRAYS)
        read = ~(magnitude < self.decisive[sel]) & (best >= 0)
        reading = np.where(read, best, -1)
        self.reading[sel] = reading
        self.quiet_time[sel] = quiet_for(self.quiet_time[sel], read, dt, ARRAYS)
        if np.count_nonzero(read):  # the evidence
            hit = rows[read]
            on = np.arange(self.G)[:, None] == reading[read]
            self.evidence[:, hit] = vote(self.evidence[:, hit], on, dt[read], ARRAYS)
        return reading
