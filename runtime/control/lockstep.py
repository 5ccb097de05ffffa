"""The lock-step engine: many simulated trials through one loop, their state arrays over the trial axis.

Each trial is built as for the scalar loop (`runtime.trial.build` gives a `ControlLoop` over a
`TrayWorld`); the engine takes the parts' parameters from those loops into `Lanes` (named arrays,
one column per running trial) and runs the same multi-rate loop (see loop.py) over them, calling
the very laws the scalar parts call -- the filter's `section`, the safety checks, the goal sites,
the recogniser's `goal_features` and `score`, the action force, the admittance -- on arrays
(`plant.kernel.ARRAYS`) instead of floats; the trays are one `TrayBatch`. At the HLC rate the
grasp, the machines' inputs (RobotInterface.refresh's laws) and the ends are arrays too, and so is
a tick that fires nothing: each chart's guards are evaluated for all its machines at once
(`statecharts.arrays`), and where all are false the state's `during` actions run on the arrays
(hlc_arrays.py). Only a machine that starts or fires runs in plain Python, on its inputs copied
into its record (`RobotInterface.inputs`), which the engine reads back for what the actions
changed. A finished trial's lane is left to compute for nobody until a few more have finished or
trials join (its columns out of every array cost the same for one trial as for eight, and trials
end together, on HLC ticks). The next trials waiting join in the free places (`width` run at
once), each with its clock, period and random streams its own from 0, so it runs as it runs
alone. A trial joins only at a period where every rate's phase is the same for all (a multiple
of the recogniser's, the HLC's and the recording periods: every 20 ms at the defaults), so one
shared period index gives each trial's phases.

Every array has the trial axis last, (..., n): a quantity's values over the trials are one
contiguous row, and a per-trial number multiplies a row without broadcasting a column (either
costs several times a plain operation on arrays this size; at a few hundred trials the fixed
cost of each numpy call is most of the engine's time). For the same reason a choice between two
values made every period is made in place, on an array the period has just computed
(`np.putmask`, `np.copyto` with `where=`): `np.where` costs three times as much.

A law gives the same bits on floats and on arrays (tests/kernel checks each), so a trial's bits
do not depend on which trials share its batch: + - * / sqrt are exact per element, the yaws' cos
and sin have libm's bits (plant/trig.py), and the LDA's sum runs term by term left to right,
never a matrix product or a reduction (BLAS blocks its sums by size, `np.sum` pairs them).
Recorded rows stay arrays (lane_rows.py) until each trial's recorder takes them.

With nothing left to join, the last few running trials (fewer than `TAIL`) leave the batch and
finish alone, each in its own ControlLoop from the state the arrays hold (`Resume`), their trays
handed back to their TrayWorlds: over a handful of lanes the arrays' fixed cost per period is
more than they save.

Trials in one batch share their rates and their numbers of goals and filter sections
(`batch_key`); `runtime.trial.run_trials` groups them so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from proactive_hri.plant import columns
from proactive_hri.plant.goals import direction, on_site
from proactive_hri.plant.kernel import ARRAYS
from proactive_hri.plant.trays import TrayBatch
from proactive_hri.statecharts.arrays import Values, array_plan

from ..intent.features import goal_features
from ..intent.recognizer import decision, score
from .action_force import approach
from .admittance import admit, toward
from .filters import section
from .hlc_arrays import Perception, functions, run_durings, usable
from .lane_rows import LaneRows
from .interface import along, conflicting, held_for, idle_for
from .loop import (BEHAVIOUR_ABORT, ENDED_BY, ControlLoop, LoopEnd, Resume, active, ended_by, grasps, peak,
                   stretch, uncollected)
from .safety import NON_FINITE, at_rest, finite_sample, ramp, stale, stale_reason


JOIN = 8  # trials join at least this many at once (an eighth of a narrower batch, or all that are left): each joining costs its concatenations
TAIL = 12  # with nothing left to join, fewer trials than this go on alone: the arrays' fixed cost per period is more than they save


def batch_key(loop: ControlLoop) -> tuple:
    """What the trials of one lock-step batch must share."""
    return (loop.rates, len(loop.interface.layout.positions), len(loop.robot_filter.sections),
            len(loop.recognizer.goals))


def _last(values: np.ndarray) -> np.ndarray:
    """`values` (n, ...) with the trial axis moved last, contiguous."""
    return np.ascontiguousarray(np.moveaxis(values, 0, -1))


def _aimed_at(goals: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """(2, n): the position of each trial's aimed goal (of goal 0 where none is aimed)."""
    return goals[:, np.where(goal >= 0, goal, 0), np.arange(len(goal))]


def _none(values: np.ndarray) -> list:
    """A goal's index per lane (-1: none) as the chart reads it (None: none)."""
    return np.where(values >= 0, values, None).tolist()


def _rows(m: int, values: list) -> np.ndarray:
    """(m, n): `values` in each of m rows. A per-trial number that meets an (m, n) quantity is
    kept so: a row broadcast over rows costs twice and a half what an operation on equal shapes does."""
    return np.tile(np.array(values, dtype=float), (m, 1))


def at_goal(x, y, goals, site2) -> np.ndarray:
    """GoalLayout.at_goal over the trials: the index of the first goal site (`goals` (2, G, n), their
    squared radii `site2` (G, n)) the tray centre is on, or -1. (Without its ring test: that only
    skips the sites of a point outside the ring that holds them all.)"""
    hit = on_site(x, y, goals[0], goals[1], site2)  # (G, n)
    site = np.full(len(x), -1)
    if np.count_nonzero(hit):
        for g in range(len(hit) - 1, -1, -1):  # the first site hit, as the scalar loop: the last put wins
            np.putmask(site, hit[g], g)
    return site


@dataclass(slots=True)
class Lanes:
    """Every running trial's parameters and state, one column per trial (the trial axis last)."""
    # the admittance, per axis (3, n); the action force's dT / T_transient, (2, n) as the force it multiplies
    B: np.ndarray
    inv: np.ndarray
    a_max: np.ndarray
    v_max: np.ndarray
    force_gain: np.ndarray
    goals: np.ndarray  # (2, G, n)
    site2: np.ndarray  # (G, n), as the goals' distances
    sos: np.ndarray  # (S, 5, 6 channels, n)
    rec_goals: np.ndarray  # the recogniser's: (2, G, n), weights (F, G, n), intercepts (G, n), idle |F|^2
    rec_W: np.ndarray
    rec_b: np.ndarray
    rec_idle2: np.ndarray
    idle2: np.ndarray
    stop_time: np.ndarray
    stale_after: np.ndarray
    grasp2: np.ndarray  # the grasp's |F_H|^2
    hlc_period: np.ndarray
    record_every: np.ndarray
    lane: np.ndarray  # each column's trial
    k0: np.ndarray  # the shared period each trial joined at
    # state
    velocity: np.ndarray  # (3, n)
    commanded: np.ndarray  # (3, n)
    force: np.ndarray  # the action force F_act (2, n)
    ref: np.ndarray  # its F_ref (2, n)
    aimed_magnitude: np.ndarray  # (2, n), as F_ref: |F_ref| where a goal is aimed, else 0
    magnitude: np.ndarray  # |F_ref|
    goal: np.ndarray  # the aimed goal, -1: none
    aim: np.ndarray  # its position (2, n)
    z: np.ndarray  # the filters' state: (sections, (z0, z1), 6 channels: the robot's F_x, F_y, T_z, the human's, n)
    filtered: np.ndarray  # (6, n)
    last_force_t: np.ndarray
    intent: np.ndarray
    human_active: np.ndarray
    peak2: np.ndarray
    state: np.ndarray  # the recorded state's index (ControlLoop.state)
    rec_slot: np.ndarray  # its block of rows (lane_rows.py) and the rows in it
    rec_fill: np.ndarray
    grasped: np.ndarray
    # the HLC's own (RobotInterface's): the human's last recognised goal (-1: none), idle time, conflict and its timer
    human_goal: np.ndarray
    idle_for: np.ndarray
    conflict: np.ndarray
    held: np.ndarray
    done: np.ndarray  # the machine is in a final state
    aborted: np.ndarray  # its abort_ramp ran
    tripped_at: np.ndarray  # NaN: not tripped
    n_steps: np.ndarray
    last_k: np.ndarray  # its last period (shared index)
    # the machine as the arrays tick it when it fires nothing (hlc_arrays.py): its chart's plan (-1: none,
    # it always ticks alone), its active leaf (-1: not started), its bound constants, include slots and
    # timers' entry times (rows: the plan's), |F_ref|'s limits, the perception block's evidence (G, n)
    plan: np.ndarray
    leaf: np.ndarray
    bound: np.ndarray
    slots: np.ndarray
    entered: np.ndarray
    f_min: np.ndarray
    f_max: np.ndarray
    evidence: np.ndarray
    evidence_time: np.ndarray
    likely_goal: np.ndarray

    def join(self, other: "Lanes") -> None:
        """`other`'s trials join as the last columns."""
        columns.join(self, other)

    def keep(self, keep: np.ndarray) -> None:
        """Only the columns where `keep` is True stay."""
        columns.keep(self, np.flatnonzero(keep))


class LockStep:
    """`loops` run `width` at a time (all at once by default): as running trials end, the next
    join in their place, each on its own clock (time and period from 0). New trials join only at
    periods where every rate's phase is the same for all (multiples of the recogniser's, the HLC's
    and the recording periods), so `k % every` is every trial's own."""

    def __init__(self, loops: list[ControlLoop], width: int | None = None, columns: tuple | None = None):
        # `columns`: the recorder columns the rows fill (None: all; lane_rows.py), for a reader that needs few
        self.columns = columns
        keys = {batch_key(loop) for loop in loops}
        if len(keys) != 1:
            raise ValueError("a lock-step batch needs trials with the same rates, goals and filter order")
        self.loops = list(loops)
        self.width = len(self.loops) if width is None else max(1, int(width))
        self.rates = loops[0].rates
        self.plans: list = []  # the charts' ArrayPlans, as `Lanes.plan` numbers them
        for loop in loops:
            plan = array_plan(loop.chart)
            if usable(plan) and plan not in self.plans:
                self.plans.append(plan)
        self._tables = [max((len(getattr(p, name)) for p in self.plans), default=0) for name in ("bound", "slots", "owners")]
        self.plant = TrayBatch([loop.plant for loop in loops[:self.width]])
        self.lanes = self._arrays(self.loops[:self.width], 0)
        n = len(self.loops)
        self.ends: list[LoopEnd | BaseException | None] = [None] * n
        self.lap = None  # lap(part): charge the time since the last lap to `part` (runtime/bench/batch.py)
        self.last_pose = [None] * n  # each trial's tray pose when it ended
        self.lanes_run = 0  # running lanes summed over the periods (its mean: lanes_run / periods)
        self.periods = 0

    def _arrays(self, loops: list[ControlLoop], first: int) -> Lanes:
        """The parameters and starting state of `loops` (lanes first, first + 1, ...)."""
        n = len(loops)
        axes = _last(np.array([loop.admittance.axes for loop in loops]).reshape(n, 3, 4))  # (3 axes, (B, inv, a_max, v_max), n)
        forces = [loop.interface.force for loop in loops]
        layouts = [loop.interface.layout for loop in loops]
        sections = _last(np.array([loop.robot_filter.sections for loop in loops]).reshape(n, -1, 5))  # (S, 5, n)
        rec = [loop.recognizer for loop in loops]
        G = len(loops[0].interface.layout.positions) if loops else 0
        goal = np.array([-1 if f.goal is None else f.goal for f in forces], dtype=np.int64)
        goals = _last(np.array([lay.positions for lay in layouts], dtype=float).reshape(n, G, 2).transpose(0, 2, 1))
        return Lanes(
            B=axes[:, 0], inv=axes[:, 1], a_max=axes[:, 2], v_max=axes[:, 3],
            force_gain=_rows(2, [f.gain for f in forces]),
            goals=goals,
            site2=_rows(G, [lay.site_radius * lay.site_radius for lay in layouts]),
            sos=np.ascontiguousarray(np.broadcast_to(sections[:, :, None], (*sections.shape[:2], 6, n))),
            rec_goals=_last(np.array([r.goals for r in rec], dtype=float).reshape(n, -1, 2).transpose(0, 2, 1)),
            rec_W=_last(np.array([r.model.coef for r in rec], dtype=float).reshape(n, len(rec[0].goals) if rec else 0, -1)
                        .transpose(0, 2, 1)),
            rec_b=_last(np.array([r.model.intercept for r in rec], dtype=float).reshape(n, -1)),
            rec_idle2=np.array([r.idle_force * r.idle_force for r in rec], dtype=float),
            idle2=np.array([loop.idle_force * loop.idle_force for loop in loops], dtype=float),
            stop_time=np.array([loop.safety.stop_time for loop in loops], dtype=float),
            stale_after=np.array([loop.safety.stale_after for loop in loops], dtype=float),
            grasp2=np.array([loop.grasp_force * loop.grasp_force for loop in loops], dtype=float),
            hlc_period=np.array([loop.interface.hlc_period for loop in loops], dtype=float),
            record_every=np.array([loop.recorder.every if loop.recorder is not None else 0 for loop in loops],
                                  dtype=np.int64),
            lane=np.arange(first, first + n),
            k0=np.zeros(n, dtype=np.int64),
            velocity=np.zeros((3, n)), commanded=_last(np.array([loop.commanded for loop in loops], dtype=float).reshape(n, 3)),
            force=np.zeros((2, n)), ref=np.zeros((2, n)),
            aimed_magnitude=_rows(2, [0.0 if f.goal is None else f.magnitude for f in forces]),
            magnitude=np.array([f.magnitude for f in forces], dtype=float),
            goal=goal, aim=_aimed_at(goals, goal),
            z=np.zeros((sections.shape[0], 2, 6, n)), filtered=np.zeros((6, n)), last_force_t=np.full(n, np.nan),
            intent=np.full(n, -1), human_active=np.zeros(n, dtype=bool), peak2=np.zeros(n),
            state=np.zeros(n, dtype=np.int64),
            rec_slot=np.zeros(n, dtype=np.int64), rec_fill=np.zeros(n, dtype=np.int64),
            grasped=np.zeros(n, dtype=bool), tripped_at=np.full(n, np.nan),
            human_goal=np.full(n, -1), idle_for=np.zeros(n), conflict=np.zeros(n, dtype=bool), held=np.zeros(n),
            done=np.zeros(n, dtype=bool), aborted=np.zeros(n, dtype=bool),
            n_steps=np.zeros(n, dtype=np.int64), last_k=np.zeros(n, dtype=np.int64),
            plan=np.array([self._plan_of(loop) for loop in loops], dtype=np.int64), leaf=np.full(n, -1),
            bound=np.zeros((self._tables[0], n)), slots=np.zeros((self._tables[1], n)),
            entered=np.zeros((self._tables[2], n)),
            f_min=np.array([f.F_min for f in forces], dtype=float), f_max=np.array([f.F_max for f in forces], dtype=float),
            evidence=np.zeros((G, n)), evidence_time=np.zeros(n), likely_goal=np.full(n, -1),
        )

    def _plan_of(self, loop: ControlLoop) -> int:
        plan = array_plan(loop.chart)
        return self.plans.index(plan) if plan in self.plans else -1

    def run(self, durations: list[float], on_end=None) -> list[LoopEnd | BaseException]:
        """Run every trial until it ends (as `ControlLoop.run`); a trial that raises gets its exception.
        `on_end(i, end, last_pose)` hears of each trial as it ends (its loop is then final)."""
        self.on_end = on_end
        with uncollected():
            try:
                self._run(durations)
            finally:
                self.plant.close()
        return self.ends

    def _fail(self, row: int, exc: BaseException) -> None:
        lane = int(self.lanes.lane[row])
        if self.ends[lane] is None:
            self.ends[lane] = exc
        self._failed[row] = True

    def _begin(self, first: int, last: int, k: int) -> None:
        """Trials first..last-1 (their arrays and trays in place) start at period `k`; those with
        nothing to run end at once, as ControlLoop.run."""
        if last == len(self.loops):  # none joins after them
            self.plant.last_joined()
        a = self.lanes
        n = last - first
        rows = slice(len(a.lane) - n, None)
        a.n_steps[rows] = [int(round(d / self.rates.dt)) for d in self._durations[first:last]]
        a.k0[rows] = k
        a.last_k[rows] = k + a.n_steps[rows] - 1
        for loop in self.loops[first:last]:
            loop.begin()
        a.state[rows] = [loop.state for loop in self.loops[first:last]]
        a.rec_slot[rows] = self._rows.join(n)
        self._failed = np.concatenate([self._failed, np.zeros(n, dtype=bool)])
        self._gone = np.concatenate([self._gone, np.zeros(n, dtype=bool)])
        self._lanes = a.lane.tolist()
        empty = a.n_steps <= 0
        empty[:len(a.lane) - n] = False
        if np.count_nonzero(empty):
            for row in np.flatnonzero(empty).tolist():
                lane = self._lanes[row]
                self.ends[lane] = LoopEnd("no-grasp", 0.0, 0, None, None, 0.0)
                self.last_pose[lane] = tuple(self.plant.pose[:, row].tolist())
                self._hand_rows(row, lane)
                self._ended(lane)
            self._retire(~empty)

    def _admit(self, k: int) -> None:
        """Pending trials join in free lanes, up to `width` running."""
        first = self._next
        last = min(len(self.loops), first + self.width - self._running)
        if last <= first:
            return
        self._next = last
        self._compact()
        self.lanes.join(self._arrays(self.loops[first:last], first))
        self.plant.admit([loop.plant for loop in self.loops[first:last]])
        self._begin(first, last, k)

    def _run(self, durations: list[float]) -> None:
        a = self.lanes
        self._durations = list(durations)
        dt = self.rates.dt
        intent_every, hlc_every = self.rates.intent_every, self.rates.hlc_every
        every = {int(loop.recorder.every) if loop.recorder is not None else 0 for loop in self.loops}
        self._every = next(iter(every)) if len(every) == 1 else None  # one recording rate for all (0: none records)
        align = math.lcm(intent_every, hlc_every, *(e for e in every if e > 0))
        # A reading is read if an HLC tick or a recorded row falls before the next replaces it (as the
        # scalar loop, unrecorded, computes only those): per phase of `align`, whether it is.
        self._rows = LaneRows(self.columns)
        self._rows_intent = self._rows.columns is None or "intent" in self._rows.columns  # rows that need a reading
        read_by = [k for k in range(align) if k % hlc_every == 0 or (self._rows_intent and self._every is not None
                                                                      and self._every > 0 and k % self._every == 0)]
        self._read = [self._every is None or any(j <= k < j + intent_every for k in read_by) for j in range(align)]
        self.plant.reset()
        self._unread = None  # the last reading's inputs while it is not recognised (_catch_up)
        self._failed = np.zeros(0, dtype=bool)
        self._gone = np.zeros(0, dtype=bool)  # lanes whose trial has ended, still in the arrays (`_finish`)
        self._n_gone = 0
        self._lanes = []
        n0 = len(a.lane)
        self._next = n0
        self._begin(0, n0, 0)
        k = 0
        with np.errstate(all="ignore"):  # NaN and division by zero propagate as in the scalar loop
            while True:
                if (self._next < len(self.loops) and k % align == 0
                        and self._running <= self.width - min(JOIN, max(1, self.width // 8), len(self.loops) - self._next)):
                    self._admit(k)
                if not self._running:
                    if self._next >= len(self.loops):
                        break
                    k += align - k % align  # nothing running: on to the next period new trials may join at
                    continue
                local = k - a.k0  # each trial's own period
                self.lanes_run += self._running
                self.periods += 1
                self._step(k, local, local * dt, dt, intent_every, hlc_every)
                k += 1
                if self._next >= len(self.loops) and 0 < self._running < TAIL:
                    self._go_alone(k)
                    break

    def _step(self, k: int, local: np.ndarray, t: np.ndarray, dt: float, intent_every: int, hlc_every: int) -> None:
        """One period: `k` the shared period (its phases every trial's), `local` and `t` each trial's own."""
        a, plant, loops = self.lanes, self.plant, self.loops
        lanes = self._lanes
        n = len(lanes)
        pose, twist, force_t = plant.pose, plant.twist, plant.force_t  # (3, n), (3, n), (n,)
        x, y = pose[0], pose[1]

        # The safety supervisor's check of the sample (SafetySupervisor.sample_ok), then the 200 Hz filter.
        new_reading = force_t != a.last_force_t
        r, h = plant.robot_wrench, plant.human_wrench
        largest = np.abs(np.concatenate([pose, twist, r, h])).max()  # NaN if any is NaN
        if not largest < 1e300:  # some sum of a sample's twelve numbers may not be finite: the supervisor's own sums
            ok = finite_sample(pose, twist, r, h, new_reading, ARRAYS)
        else:
            ok = None  # every lane's sample is fine
        old = stale(t, force_t, a.stale_after)
        if ok is not None or np.count_nonzero(old):
            ok = np.ones(n, dtype=bool) if ok is None else ok
            for row in np.flatnonzero((~ok | old) & ~self._gone).tolist():
                safety = loops[lanes[row]].safety
                tr = float(t[row])
                safety.trip(tr, NON_FINITE if not ok[row] else stale_reason(tr, float(force_t[row])))
                a.tripped_at[row] = safety.tripped_at
            use = ok & new_reading
        else:
            use = new_reading
        if np.count_nonzero(use) == n:
            self._filter(slice(None), r, h, force_t)
        elif np.count_nonzero(use):
            self._filter(np.flatnonzero(use), r, h, force_t)
        filtered = a.filtered
        frx, fry, frt, fhx, fhy, fht = filtered
        str_x, str_y, str_t, stretch2 = stretch(frx, fry, frt, fhx, fhy, fht, plant.cos, plant.sin)
        a.peak2 = peak(stretch2, a.peak2, a.grasped, ARRAYS)
        on_goal = at_goal(x, y, a.goals, a.site2)
        lap = self.lap
        if lap:
            lap("laws")

        if k % intent_every == 0:
            a.human_active = active(fhx, fhy, a.idle2)
            if self._read[k % len(self._read)]:
                a.intent = self._recognise(slice(None), fhx, fhy, x, y, twist, str_x, str_y, str_t)
                self._unread = None
            else:  # nothing reads it but the last row of a trial coming to rest, or one going alone, before the next
                # (_catch_up; the filtered forces copied: the next reading is filtered in place)
                self._unread = (a.lane, fhx.copy(), fhy.copy(), x, y, twist, str_x, str_y, str_t)
            if lap:
                lap("recogniser")

        ended = np.zeros(n, dtype=bool)
        if k % hlc_every == 0:
            aimed = a.goal >= 0
            U = self._toward(aimed, pose)  # RobotInterface.speed_to_goal, of the goal aimed before the tick
            speed_to_goal = along(twist[0], twist[1], U[0], U[1])
            np.putmask(speed_to_goal, ~aimed, 0.0)
            self._hlc(local, t, speed_to_goal, fhx * fhx + fhy * fhy, np.sqrt(stretch2), on_goal, lanes, ended)
            if lap:
                lap("HLC")

        goal = a.goal
        tripped = a.tripped_at == a.tripped_at  # NaN where not tripped
        any_tripped = bool(np.count_nonzero(tripped))
        U = self._toward((goal >= 0) & ~tripped if any_tripped else goal >= 0, pose)
        # ActionForce.step
        ref = a.aimed_magnitude * U  # |F_ref| (0 without a goal) along the direction
        force = approach(a.force, ref, a.force_gain)  # x and y rows at once
        placed = on_goal >= 0
        if np.count_nonzero(placed):  # on a goal site: no action force
            np.copyto(force, 0.0, where=placed), np.copyto(ref, 0.0, where=placed)
        a.ref, a.force = ref, force
        # Admittance.step, per axis
        wrench = filtered[0:3].copy()
        wrench[0:2] += force
        velocity = admit(a.velocity, wrench, a.B, a.inv, a.a_max, a.v_max, dt, ARRAYS)
        a.velocity = command = velocity
        if any_tripped:  # the abort ramp (SafetySupervisor.scale, Admittance.toward)
            scale = ramp(t, a.tripped_at, a.stop_time, ARRAYS)  # (NaN: 0)
            command = toward(a.commanded, velocity * scale, a.a_max, dt, ARRAYS)
            np.copyto(command, velocity, where=~tripped)
        a.commanded = command
        if lap:
            lap("laws")
        plant.step(dt, command, self._fail, lap)

        # the trials that end this period: the HLC's ends, aborts come to rest, failures; and at their time
        resting = at_rest(t, a.tripped_at, a.stop_time) if any_tripped else None
        stop = ended if resting is None else ended | resting
        if np.count_nonzero(self._failed):
            stop = stop | self._failed
        timeout = a.last_k <= k
        if self._n_gone:
            stop &= ~self._gone
            timeout &= ~self._gone
        every = self._every
        if every is None:  # trials recording at different rates
            record = (a.record_every > 0) & ((local % np.maximum(a.record_every, 1) == 0) | stop)
        else:  # all at one rate (0: none records)
            record = None if not every else stop if k % every else np.ones(n, dtype=bool)
        if record is not None and self._n_gone:
            record &= ~self._gone
        if record is not None and np.count_nonzero(record):
            if self._unread is not None and self._rows_intent:  # rows recorded as they stop, their intent unread
                self._catch_up(np.flatnonzero(record))
            self._record(t, pose, twist, command, filtered, str_x, str_y, str_t, record)
        done = stop | timeout
        if np.count_nonzero(done):
            self._finish(local, t, dt, done, resting, timeout, pose, lanes)
        if lap:
            lap("recording")

    def _go_alone(self, k: int) -> None:
        """The running trials leave the batch and each finishes in its own ControlLoop, from the
        state the arrays hold (its parts take theirs, its plant its tray), as it would have here."""
        self._compact()
        a = self.lanes
        if self._unread is not None:  # each goes on with the last reading's intent, as it would have here
            self._catch_up(np.arange(len(self._lanes)))
        worlds = self.plant.hand_back(self.rates.dt)
        # the filters' state per section, as WrenchFilter holds it: z0 and z1 of each channel in turn,
        # the robot's F_x, F_y, T_z, then the human's (the engine's z: (sections, (z0, z1), 6 channels, n))
        z = a.z
        n, sections = z.shape[-1], z.shape[0]
        columns = zip(self._lanes, worlds, (k - a.k0).tolist(), a.filtered.T.tolist(), a.last_force_t.tolist(),
                      a.intent.tolist(), a.human_active.tolist(), a.peak2.tolist(), a.commanded.T.tolist(),
                      a.velocity.T.tolist(), a.force.T.tolist(), a.ref.T.tolist(),
                      z.transpose(3, 0, 2, 1).reshape(n, sections, 12).tolist())
        self._hand_hlc(np.arange(len(self._lanes)))
        for row, (lane, world, local, filtered, last_t, intent, active, peak2, commanded, velocity, f_act, f_ref, zs) \
                in enumerate(columns):
            loop = self.loops[lane]
            self._hand_rows(row, lane)
            last_t = None if last_t != last_t else last_t  # NaN: nothing filtered yet
            loop.robot_filter.restore([s[:6] for s in zs], last_t, filtered[:3])
            loop.human_filter.restore([s[6:] for s in zs], last_t, filtered[3:])
            loop.admittance.velocity = tuple(velocity)
            force = loop.interface.force
            (force.fx, force.fy), (force.ref_x, force.ref_y) = f_act, f_ref
            resume = Resume(local, tuple(filtered), last_t, None if intent < 0 else intent, active, peak2, commanded)
            try:
                end = loop.run(self._durations[lane], resume)
                last = tuple(world.read().pose)
            except Exception as exc:  # noqa: BLE001 - reported per trial
                end, last = exc, None
            finally:
                world.close()
            self.ends[lane], self.last_pose[lane] = end, last
            self._ended(lane)
        self._lanes = []

    def _hand_hlc(self, rows: np.ndarray) -> None:
        """What the arrays' ticks (`_quiet`) changed since each trial's own last tick, into its interface:
        the record its next refresh starts from (RobotInterface.refresh), |F_ref| and the evidence."""
        a = self.lanes
        for row in rows[a.plan[rows] >= 0].tolist():
            iface = self.loops[self._lanes[row]].interface
            inputs = iface.inputs
            inputs["idle_for"], inputs["conflict"] = float(a.idle_for[row]), bool(a.conflict[row])
            inputs["f_ref"] = iface.force.magnitude = float(a.magnitude[row])
            inputs["evidence_time"] = float(a.evidence_time[row])
            likely, last = int(a.likely_goal[row]), int(a.human_goal[row])
            inputs["likely_goal"], iface.last_human_goal = (None if likely < 0 else likely), (None if last < 0 else last)
            iface.evidence = a.evidence[:, row].tolist()
            iface._conflict_timer.held = float(a.held[row])

    def _catch_up(self, rows: np.ndarray) -> None:
        """The intent of running `rows` from the last reading, which was left unrecognised (`_unread`:
        its inputs and the lanes running then, in order; trials may have left since, none joined).
        Every input kept must be that period's own: the pose, twist and stretch are new arrays each
        period, the filtered forces a copy."""
        lanes, fhx, fhy, x, y, twist, str_x, str_y, str_t = self._unread
        at = rows if lanes is self.lanes.lane else np.searchsorted(lanes, self.lanes.lane[rows])
        self.lanes.intent[rows] = self._recognise(rows, fhx[at], fhy[at], x[at], y[at], twist[:, at], str_x[at],
                                                 str_y[at], str_t[at])

    def _toward(self, aimed: np.ndarray, pose: np.ndarray) -> np.ndarray:
        """GoalLayout.direction, x and y rows: the unit vector toward each trial's aimed goal where
        `aimed`, (0, 0) elsewhere."""
        n = len(aimed)
        if not np.count_nonzero(aimed):
            return np.zeros((2, n))
        aim = self.lanes.aim
        U = np.array(direction(aim[0], aim[1], pose[0], pose[1], ARRAYS))
        if np.count_nonzero(aimed) < n:
            np.copyto(U, 0.0, where=~aimed)
        return U

    def _filter(self, rows, r, h, force_t) -> None:
        """WrenchFilter.update of both sensors' new readings, in the lanes `rows`: the six channels
        (robot F_x, F_y, T_z, human F_x, F_y, T_z) through each `section` at once."""
        a = self.lanes
        a.last_force_t[rows] = force_t[rows]
        value = np.concatenate([r[:, rows], h[:, rows]])
        z = a.z[..., rows]  # (a view when `rows` is every lane)
        for j, (b0, b1, b2, a1, a2) in enumerate(a.sos[..., rows]):
            value, z[j, 0], z[j, 1] = section(value, z[j, 0], z[j, 1], b0, b1, b2, a1, a2)
        a.filtered[:, rows] = value
        if not isinstance(rows, slice):
            a.z[..., rows] = z

    def _recognise(self, rows, fx, fy, x, y, twist, str_x, str_y, str_t) -> np.ndarray:
        """LdaRecognizer.__call__ of the lanes `rows` (fx ... str_t theirs): `goal_features` of every
        goal, `score`, the `decision`."""
        a = self.lanes
        goals = a.rec_goals[..., rows]  # (2, G, n)
        f, v, p = goal_features(fx, fy, twist[0], twist[1], x, y, goals[0], goals[1], ARRAYS)  # (G, n) each
        x = np.concatenate([f, v, p, np.stack([str_x, str_y, str_t, twist[2]])])[:, None]  # (F, 1, n)
        scores = score(a.rec_b[:, rows], a.rec_W[..., rows], x, ARRAYS)  # (G, n)
        finite, intent = decision(scores, fx, fy, a.rec_idle2[rows], ARRAYS)
        if np.count_nonzero(finite) < len(finite):
            for row in np.arange(len(self._lanes))[rows][~finite & ~self._gone[rows]].tolist():
                recognizer = self.loops[self._lanes[row]].recognizer
                recognizer.safety_flag = True
                recognizer.nonfinite_samples += 1
        return intent

    def _hlc(self, k, t, speed_to_goal, human2, stretch, on_goal, lanes, ended) -> None:
        """Each running trial's HLC tick (ControlLoop.hlc_tick): the grasp and the machine's inputs
        computed here for every lane (interface.py's laws); the machines that fire nothing run their
        `during` actions as arrays (hlc_arrays.py), the others are started or ticked on their inputs,
        copied into their record (`RobotInterface.inputs`, the conflict timer) before and read back
        after, what the actions changed (the aim, |F_ref|, the evidence, the timer, an abort) taken into
        the arrays; then the ends, as the scalar tick decides them."""
        a = self.lanes
        grasping = ~a.grasped & grasps(human2, a.grasp2)
        started = a.grasped | grasping
        if np.count_nonzero(self._failed) or self._n_gone:
            started &= ~(self._failed | self._gone)
        if not np.count_nonzero(started):
            return
        run = started & ~a.done  # the machines that start or tick
        intent, active, goal, period = a.intent, a.human_active, a.goal, a.hlc_period
        a.human_goal = np.where(run & (intent >= 0), intent, a.human_goal)
        a.idle_for = np.where(run, idle_for(active, a.idle_for, period, ARRAYS), a.idle_for)
        conflict = conflicting(active, intent, goal)
        held, conflict_for, no_conflict_for = held_for(conflict, a.conflict, a.held, period, ARRAYS)
        quiet = self._quiet(run, t, conflict, conflict_for, no_conflict_for, stretch, speed_to_goal, on_goal)
        if quiet is not None:
            run &= ~quiet
            a.conflict[quiet], a.held[quiet] = conflict[quiet], held[quiet]
        parts = self._hlc_parts(lanes)
        if np.count_nonzero(grasping):
            for row in np.flatnonzero(grasping & started).tolist():
                loop = parts[row][1]
                loop.grasp_t = ti = float(t[row])
                loop.interface.log_grasp(ti)
        a.grasped |= started
        if np.count_nonzero(run):
            self._tick_alone(np.flatnonzero(run), parts, t, conflict, conflict_for, no_conflict_for, held, stretch,
                             speed_to_goal, on_goal)
        a.aimed_magnitude[:] = np.where(goal >= 0, a.magnitude, 0.0)
        a.aim = _aimed_at(a.goals, goal)
        # the ends (ControlLoop.hlc_tick's)
        aborted = started & a.aborted
        if np.count_nonzero(aborted):
            for row in np.flatnonzero(aborted).tolist():
                safety = parts[row][1].safety
                safety.trip(float(t[row]), BEHAVIOUR_ABORT)
                a.tripped_at[row] = safety.tripped_at
        how = ended_by(a.done, a.aborted, on_goal, a.tripped_at == a.tripped_at, ARRAYS)  # (NaN: not tripped)
        np.putmask(how, ~started, 0)
        if np.count_nonzero(how):
            for row in np.flatnonzero(how).tolist():
                loop = parts[row][1]
                ti, lane = float(t[row]), lanes[row]
                self.ends[lane] = LoopEnd(ENDED_BY[how[row]], ti, int(k[row]), loop.grasp_t, loop.safety.reason,
                                          math.sqrt(float(a.peak2[row])))
                if on_goal[row] >= 0:
                    loop.interface.log_goal_reached(ti, int(on_goal[row]))
                ended[row] = True

    def _quiet(self, run, t, conflict, conflict_for, no_conflict_for, stretch, speed_to_goal, on_goal):
        """Where a started machine of a planned chart fires nothing this tick: its durings run here, as
        arrays, into the lanes (None: no such machine)."""
        a = self.lanes
        candidates = run & (a.leaf >= 0) & (a.plan >= 0)
        if not self.plans or not np.count_nonzero(candidates):
            return None
        inputs = {"intent": a.intent, "human_active": a.human_active, "idle_for": a.idle_for, "conflict": conflict,
                  "conflict_for": conflict_for, "no_conflict_for": no_conflict_for, "stretch": stretch,
                  "speed_to_goal": speed_to_goal, "aimed_goal": a.goal, "f_ref": a.magnitude, "time_in_trial": t,
                  "likely_goal": a.likely_goal, "evidence_time": a.evidence_time}
        state = Perception(a.magnitude.copy(), a.evidence.copy(), a.evidence_time.copy(), a.likely_goal.copy())
        alone = ~candidates
        for p, plan in enumerate(self.plans):
            here = candidates & (a.plan == p)
            if not np.count_nonzero(here):
                continue
            leaf = np.where(here, a.leaf, 0)
            values = Values(dict(inputs), functions(on_goal), a.slots, a.bound, t, a.entered)
            alone |= here & plan.firing(leaf, values)
            values.inputs.update(f_ref=state.magnitude, likely_goal=state.likely_goal,
                                 evidence_time=state.evidence_time)
            alone |= run_durings(plan, leaf, here & ~alone, values, state, a.intent, a.hlc_period, a.f_min, a.f_max)
            if values.unsafe is not None:
                alone |= here & values.unsafe
        quiet = candidates & ~alone
        np.copyto(a.magnitude, state.magnitude, where=quiet)
        np.copyto(a.evidence, state.evidence, where=quiet)
        np.copyto(a.evidence_time, state.evidence_time, where=quiet)
        np.copyto(a.likely_goal, state.likely_goal, where=quiet)
        return quiet

    def _tick_alone(self, rows, parts, t, conflict, conflict_for, no_conflict_for, held, stretch, speed_to_goal,
                    on_goal) -> None:
        """The machines of `rows`, each started or ticked in plain Python on its inputs (RobotInterface.refresh,
        its values from the arrays), what its actions changed read back."""
        a = self.lanes
        running = [parts[row] for row in rows.tolist()]
        values = zip(running, _none(a.intent[rows]), a.human_active[rows].tolist(), a.idle_for[rows].tolist(),
                     conflict[rows].tolist(), conflict_for[rows].tolist(), no_conflict_for[rows].tolist(),
                     held[rows].tolist(), stretch[rows].tolist(), speed_to_goal[rows].tolist(), _none(a.goal[rows]),
                     a.magnitude[rows].tolist(), t[rows].tolist(), _none(on_goal[rows]), _none(a.human_goal[rows]),
                     _none(a.likely_goal[rows]), a.evidence_time[rows].tolist(), a.evidence[:, rows].T.tolist())
        failed = []
        for (row, loop, iface, inputs, timer, clock), seen, active_, idle_, conflict_, for_, not_for, held_, stretch_, \
                speed, aimed, magnitude, ti, on, last, likely, evidence_time, evidence in values:
            inputs["intent"], inputs["human_active"], inputs["idle_for"] = seen, active_, idle_
            inputs["conflict"], inputs["conflict_for"], inputs["no_conflict_for"] = conflict_, for_, not_for
            inputs["stretch"], inputs["speed_to_goal"], inputs["aimed_goal"] = stretch_, speed, aimed
            inputs["f_ref"], inputs["time_in_trial"] = magnitude, ti
            inputs["likely_goal"], inputs["evidence_time"], iface.evidence = likely, evidence_time, evidence
            iface.on_goal, iface.last_human_goal, timer.held, clock.t = on, last, held_, ti
            iface.force.magnitude = magnitude
            try:
                machine = loop.machine
                if machine is None:  # the HLC starts at the grasp
                    machine = loop.machine = loop.chart.start(iface.bindings())
                    if a.plan[row] >= 0:
                        plan = self.plans[a.plan[row]]
                        a.bound[:len(plan.bound), row] = plan.bound_values(machine.params)
                else:
                    machine.tick()
            except Exception as exc:  # noqa: BLE001 - this trial fails, the batch goes on
                self._fail(row, exc)
                failed.append(row)
                continue
            leaf = machine.leaf
            if leaf is not loop._recorded_leaf:  # whether it is done, and the state's index, change only with the leaf
                loop._recorded_leaf = leaf
                if loop.recorder is not None:
                    loop.state = a.state[row] = loop.recorder.state_id(leaf)
                a.done[row] = machine.done
            if a.plan[row] >= 0:  # where it is, and what its timers and include slots read there
                plan = self.plans[a.plan[row]]
                a.leaf[row] = machine.leaf_index
                a.entered[:len(plan.owners), row] = [machine.entered[i] for i in plan.owners]
                a.slots[:len(plan.slots), row] = [-1 if v is None else v for v in (machine.slots[i] for i in plan.slots)]
        if failed:  # a failed trial's row keeps its values
            running = [p for p in running if not self._failed[p[0]]]
            rows = np.array([p[0] for p in running], dtype=np.intp)
        # what the actions changed, into the arrays
        forces = [p[2].force for p in running]
        a.goal[rows] = [-1 if f.goal is None else f.goal for f in forces]
        a.magnitude[rows] = [f.magnitude for f in forces]
        a.conflict[rows] = [p[3]["conflict"] for p in running]
        a.held[rows] = [p[4].held for p in running]
        a.aborted[rows] = [p[2].aborted for p in running]
        a.evidence[:, rows] = np.array([p[2].evidence for p in running], dtype=float).reshape(len(running), -1).T
        a.evidence_time[rows] = [p[3]["evidence_time"] for p in running]
        a.likely_goal[rows] = [-1 if p[3]["likely_goal"] is None else p[3]["likely_goal"] for p in running]

    def _hlc_parts(self, lanes: list[int]) -> list[tuple]:
        """(row, loop, interface, its inputs, its conflict timer, its clock) of each running lane, looked up
        again only when the running lanes change (`_lanes` is then a new list)."""
        cached = getattr(self, "_hlc_cached", None)
        if cached is not None and cached[0] is lanes:
            return cached[1]
        parts = []
        for row, lane in enumerate(lanes):
            loop = self.loops[lane]
            iface = loop.interface
            parts.append((row, loop, iface, iface.inputs, iface._conflict_timer, loop.clock))
        self._hlc_cached = (lanes, parts)
        return parts

    def _record(self, t, pose, twist, command, filtered, str_x, str_y, str_t, record) -> None:
        """The recorded row (recorder.COLUMNS) of every trial where `record`, into its block."""
        a = self.lanes
        rows = slice(None) if np.count_nonzero(record) == len(record) else np.flatnonzero(record)
        if self._rows.at is None:
            values = np.concatenate([t[None, rows], pose[:, rows], twist[:, rows], command[:, rows], filtered[:, rows],
                                     str_x[None, rows], str_y[None, rows], str_t[None, rows], a.ref[:, rows],
                                     a.force[:, rows], a.intent[None, rows], a.state[None, rows]])
        else:  # only the columns kept, in COLUMNS's order
            every = (t, *pose, *twist, *command, *filtered, str_x, str_y, str_t, *a.ref, *a.force, a.intent, a.state)
            values = np.stack([every[i][rows] for i in self._rows.at])
        lanes = a.lane[rows].tolist()
        a.rec_fill[rows] = self._rows.write(lanes, a.rec_slot[rows], a.rec_fill[rows], values.T)

    def _hand_rows(self, row: int, lane: int) -> None:
        """A trial leaving the batch: its recorder takes the rows recorded here."""
        a = self.lanes
        rows = self._rows.take(lane, int(a.rec_slot[row]), int(a.rec_fill[row]))
        recorder = self.loops[lane].recorder
        if recorder is not None:
            recorder.add_block(rows)

    def _finish(self, k, t, dt, done, at_rest, timeout, pose, lanes) -> None:
        """The trials that ended this period are done, each with its LoopEnd (as ControlLoop.run). Their
        lanes stay in the arrays, computing for nobody, until enough have ended (`_compact`): taking
        the columns out costs the same for one trial as for many."""
        a = self.lanes
        for row in np.flatnonzero(done).tolist():
            lane = lanes[row]
            loop = self.loops[lane]
            self.last_pose[lane] = tuple(self.plant.pose[:, row].tolist())
            loop.commanded = tuple(a.commanded[:, row].tolist())
            peak = math.sqrt(float(a.peak2[row]))
            kr, tr = int(k[row]), float(t[row])
            loop.k = kr + 1
            self._hand_rows(row, lane)
            if self.ends[lane] is not None:  # the HLC's end, or the trial's exception
                self._ended(lane)
                continue
            if at_rest is not None and at_rest[row]:
                self.ends[lane] = LoopEnd("abort", tr, kr + 1, loop.grasp_t, loop.safety.reason, peak)
            else:
                steps = int(a.n_steps[row])
                self.ends[lane] = LoopEnd("timeout" if loop.grasp_t is not None else "no-grasp", steps * dt, steps,
                                          loop.grasp_t, loop.safety.reason, peak)
            self._ended(lane)
        self._failed[done] = False
        self._gone |= done
        self._n_gone = int(np.count_nonzero(self._gone))
        if self._n_gone >= max(JOIN, self._running // 16):  # (else at the next join: free lanes wait for JOIN)
            self._compact()

    def _compact(self) -> None:
        """The lanes of ended trials leave the arrays."""
        if self._n_gone:
            self._retire(~self._gone)

    @property
    def _running(self) -> int:
        """The lanes whose trial runs."""
        return len(self._lanes) - self._n_gone

    def _ended(self, lane: int) -> None:
        if self.on_end is not None:
            self.on_end(lane, self.ends[lane], self.last_pose[lane])

    def _retire(self, keep: np.ndarray) -> None:
        self.lanes.keep(keep)
        self._failed = self._failed[keep]
        self._gone = self._gone[keep]
        self._n_gone = int(np.count_nonzero(self._gone))
        self.plant.retire(keep)
        self._lanes = self.lanes.lane.tolist()
