"""Many simulated trays stepped together: the lock-step plant.

Every trial's tray is its own body in one pymunk space, joined to its own kinematic grip as in
`plant.tray.TrayWorld` (built by the same `add_tray`; trays have no shapes, so they never
collide), so one `cpSpaceStep` advances them all. States are read and forces and grip twists
written in bulk (`pymunk.batch`); around the step run TrayWorld's own laws (plant/tray.py: the
handle's motion, the hand's torque, the grip's wrench) on arrays over the trial axis, so every
trial gives the bits it gives alone.

Simulated humans (`HumanPartner`) act together, as `plant.humans.batch.HumanBatch`: their 500 Hz
force and their looks as arrays, a look that decides something as each human's own Python. Other
partners stay per trial, called through the `Partner` protocol with what TrayWorld passes them.
Arrays are over the *active* trials, in the order of `lanes` (indices into the worlds given);
`retire` takes finished trials out of the arrays, `hand_back` gives the last ones their own
TrayWorlds again. A finished trial's bodies and joints stay in the space, parked, and the next trial
to join takes them over (`reuse_tray`), as new ones: Chipmunk's step walks its bodies and joints in
the order they were added, and parts allocated as trials come and go end up scattered in memory
(the step, and the bulk reads and writes, grew about fourfold over a 5,000-trial estimate).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import chain, repeat

import numpy as np
import pymunk
import pymunk.batch as bulk
from pymunk._chipmunk import lib as _cp

from . import columns, trig
from .columns import column
from .body_memory import joints_layout_matches
from .humans.batch import HumanBatch, batchable
from .pool import BlockPool
from .protocol import ZERO_WRENCH, Pose, Twist, Wrench, new
from .tray import (NOISE_BLOCK, TrayWorld, add_tray, grip_wrench, hand_torque, handle, lever, noise_block, reading_due,
                   reuse_tray)

_STATE = bulk.BodyFields.ANGLE | bulk.BodyFields.POSITION | bulk.BodyFields.VELOCITY | bulk.BodyFields.ANGULAR_VELOCITY
_POSE = [1, 2, 0]  # x, y, yaw of a state record
PARKED_MOST = 64  # finished trays kept in the space for the next trials to join; beyond, they leave it (stepped for nothing)
HUMANS_NARROWEST = 40  # fewer simulated humans than this act one by one: the arrays' fixed cost per period is more than they save
_INPUT = bulk.BodyFields.VELOCITY | bulk.BodyFields.ANGULAR_VELOCITY | bulk.BodyFields.FORCE | bulk.BodyFields.TORQUE


@dataclass(slots=True, eq=False, repr=False)
class TrayArrays:
    """Each active trial's tray, one column per trial (the last axis, `_body_ids` the first), in the
    order of `lanes`; joined and kept together (plant/columns.py)."""
    lanes: np.ndarray  # its trial, an index into `worlds`
    mass: np.ndarray  # the tray's mass, kg
    moment: np.ndarray  # its body's moment of inertia, kg m^2
    grip_offset: np.ndarray  # the robot's grip ahead of its centre, m
    neg_handle_offset: np.ndarray  # minus the human's handle behind it, m (TrayWorld's `-c * h` is c (-h), exactly)
    sensor_period: np.ndarray  # between force readings, s
    t: np.ndarray  # the trial's own clock, s
    pose: np.ndarray  # (3, n): x, y, yaw (one contiguous row per quantity, as the next three)
    twist: np.ndarray  # (3, n): vx, vy, wz
    robot_wrench: np.ndarray  # (3, n): F_x, F_y, T_z the robot's sensor last read
    human_wrench: np.ndarray  # (3, n): and the human's
    force_t: np.ndarray  # when they were read, s
    next_sensor_t: np.ndarray  # when the next reading is due, s
    cos: np.ndarray  # of the yaw
    sin: np.ndarray  # of the yaw
    noisy: np.ndarray  # its sensors are noisy
    noise_slot: np.ndarray  # its block of sensor noise, a slot of `noise`
    noise_i: np.ndarray  # the next reading's index in it (NOISE_BLOCK: used up)
    _batched: np.ndarray  # its partner acts in the human batch
    _body_ids: np.ndarray = columns.first_axis()  # (n, 2): its tray and grip, as Chipmunk names them


class TrayBatch(TrayArrays):
    """The trays of `worlds` (TrayWorlds, as `make_plant` builds them) in one space; `reset` starts
    every trial as `TrayWorld.reset(start)` would, random streams included."""

    def __init__(self, worlds: list[TrayWorld]):
        self.worlds = list(worlds)  # the arrays are built by reset, from these
        self.lanes = np.arange(len(self.worlds))
        self.space = None

    def reset(self, start: Pose = Pose()) -> None:
        worlds = self.worlds
        self.close()
        self.space = pymunk.Space()
        self.worlds, self._parts = [], []
        self._parked = []  # the parts of finished trials, still in the space, for the next to join (reuse_tray)
        self._parking = True  # until no more trials will join (`last_joined`)
        self._reordered = True  # bodies came or left since `_order` read their order
        self.noise = BlockPool((NOISE_BLOCK, 6))  # each trial's block of sensor noise, by slot
        self.felt, self.partners = [], []
        self._humans = HumanBatch([])
        self._acting, self._felt = [], []
        self._state = bulk.Buffer()  # read into, reused
        self._space = self.space._space
        self.admit(worlds, start, first=True)

    def admit(self, worlds: list[TrayWorld], start: Pose = Pose(), first: bool = False) -> None:
        """More trials join the running ones, each starting as `TrayWorld.reset(start)` would (its
        own clock at 0, random streams included); they take the next indices of `worlds`."""
        n0, n = len(self.worlds), len(worlds)
        self.worlds.extend(worlds)
        trays = [w.tray for w in worlds]
        bodies = []
        for world in worlds:
            world.close()  # its own space is not used
            if self._parked:
                parts = self._parked.pop()
                reuse_tray(parts, world.tray, start)
            else:
                parts = add_tray(self.space, world.tray, start)[2]
                self._reordered = True
            self._parts.append(parts)
            bodies.append(parts[:2])
        if first:
            self.space.step(1e-9)  # as TrayWorld.reset: pymunk's own first step, then Chipmunk directly
            self._space = self.space._space
        self._store_felt()
        for world in worlds:
            world.reset_streams()
        partners = [w.partner for w in worlds]
        joining = [p is not None and batchable(p) for p in partners]
        periods = [1.0 / t.sensor_rate for t in trays]
        pose = np.tile(np.array([[start.x], [start.y], [start.yaw]], dtype=float), (1, n))
        cos, sin = trig.cos_sin(pose[2])
        arrays = dict(
            lanes=np.arange(n0, n0 + n), mass=column(t.mass for t in trays), moment=column(b.moment for b, _ in bodies),
            grip_offset=column(t.grip_offset for t in trays), neg_handle_offset=column(-t.handle_offset for t in trays),
            sensor_period=column(periods), t=np.zeros(n), pose=pose, twist=np.zeros((3, n)),
            robot_wrench=np.zeros((3, n)), human_wrench=np.zeros((3, n)), force_t=np.zeros(n),
            next_sensor_t=column(periods), cos=cos, sin=sin,
            noisy=column((w.noise_rng is not None for w in worlds), bool), noise_slot=self.noise.take(n),
            noise_i=np.full(n, NOISE_BLOCK, dtype=np.int64), _batched=np.array(joining, dtype=bool),
            _body_ids=np.array([(body.id, grip.id) for body, grip in bodies], dtype=np.uintp).reshape(n, 2))
        if first:  # (each array its own: some are written in place)
            TrayArrays.__init__(self, **arrays)
        else:
            columns.join(self, TrayArrays(**arrays))
        self.felt.extend([ZERO_WRENCH] * n)  # each hand's reaction to its last push, per trial
        self.partners.extend(partners)
        self._all_noisy = bool(self.noisy.all())
        if len(self.lanes):
            self._order()
        self._humans.extend(HumanBatch([p for p, b in zip(partners, joining) if b]))
        self._acting, self._felt = [], []
        self._index_partners()

    def _order(self) -> None:
        """Where each active trial's tray and grip sit in Chipmunk's body order. The order is read
        again only when bodies came or left since the last read (`_reordered`: a removal moves the
        last body into the hole; parking and reusing a tray move none), every body's inputs zeroed."""
        if self._reordered:
            self._state.clear()
            bulk.get_space_bodies(self.space, bulk.BodyFields.BODY_ID, self._state)
            self._ids = np.frombuffer(self._state.int_buf(), dtype=np.uintp).copy()  # (the buffer is reused)
            self._by_id = np.argsort(self._ids)
            self._inputs = np.zeros((len(self._ids), 6))  # per body: vx, vy, w, F_x, F_y, T; written in place every step
            self._input = bulk.Buffer()
            self._input.set_float_buf(self._inputs.reshape(-1))
            self._reordered = False
        where = self._by_id[np.searchsorted(self._ids, self._body_ids, sorter=self._by_id)]
        self._trays, self._grips = where[:, 0].astype(np.intp), where[:, 1].astype(np.intp)

    def retire(self, keep: np.ndarray) -> None:
        """Keep only the trials where `keep` is True; the others have ended, and their parts are parked
        for the next trials to join (at most PARKED_MOST), or leave the space; their partners take
        nothing back from the human batch (nothing reads them again)."""
        self._store_felt()
        self._humans.keep(keep[self._batched], give=False)
        kept, gone = np.flatnonzero(keep), np.flatnonzero(~keep)
        reusable = joints_layout_matches()
        for i in self.lanes.take(gone).tolist():
            parts, self._parts[i] = self._parts[i], ()
            if not parts:  # handed back to its own world
                continue
            if reusable and self._parking and len(self._parked) < PARKED_MOST:
                self._parked.append(parts)
            else:
                self._remove(parts)
        if not self._reordered:  # the parked trays and grips rest, as a new order's zeroed inputs leave them
            self._inputs[self._trays.take(gone)] = 0.0
            self._inputs[self._grips.take(gone)] = 0.0
        self.noise.give(self.noise_slot.take(gone))
        columns.keep(self, kept)
        rows = kept.tolist()
        self.felt = [self.felt[i] for i in rows]
        self.partners = [self.partners[i] for i in rows]
        self._all_noisy = bool(self.noisy.all())
        self._index_partners()
        if len(self.lanes):
            self._order()

    def _remove(self, parts: tuple) -> None:
        # Chipmunk removes by moving its last constraint into the hole: taking the gear out before
        # the pivot keeps every other trial's pivot solved before its gear (the order its impulses
        # are applied in, and so its bits).
        self.space.remove(*reversed(parts))
        self._reordered = True

    def _store_felt(self) -> None:
        for row, felt in zip(self._acting, self._felt):  # back into the per-trial list
            self.felt[row] = felt

    def _index_partners(self) -> None:
        """The rows whose partner acts on its own (not in the human batch), their `act`s and what
        their hands feel (from `felt`); the rows of the human batch."""
        self._hrows = np.flatnonzero(self._batched)
        self._acting = [row for row, (p, b) in enumerate(zip(self.partners, self._batched.tolist()))
                        if p is not None and not b]
        self._acts = [self.partners[row].act for row in self._acting]
        self._felt = [self.felt[row] for row in self._acting]
        self._quit: list[int] = []

    def _angles(self, on_error) -> None:
        """cos and sin of every tray's yaw, with libm's bits as TrayWorld's (plant/trig.py). An infinite
        yaw fails its trial: libm's cos raises `ValueError` on it, failing the trial alone."""
        yaw = self.pose[2]
        self.cos, self.sin = c, _ = trig.cos_sin(yaw)
        if np.count_nonzero(c != c):  # NaN: of a NaN yaw (it runs on, as alone) or of an infinite one
            for row in np.isinf(yaw).nonzero()[0].tolist():
                on_error(row, ValueError("math domain error"))

    def step(self, dt: float, commanded: np.ndarray, on_error, lap=None) -> None:
        """One physics period for every active trial under its commanded grip twist (3, n).
        A partner that raises is reported as `on_error(row, exc)` and pushes nothing from then on.
        `lap(part)`, if given, is called after the partners ("partner") and at the end ("plant")."""
        x, y, yaw = self.pose
        vx, vy, wz = self.twist
        c, s = self.cos, self.sin
        rhx, rhy, hx, hy, hvx, hvy = handle(x, y, vx, vy, wz, c, s, self.neg_handle_offset)
        if 0 < len(self._hrows) < HUMANS_NARROWEST:
            self._dissolve()
        if len(self._hrows) == len(self.partners):  # every partner in the human batch: its rows are the pushes
            human = self._act_humans(hx, hy, yaw, hvx, hvy, wz, on_error)
        else:
            human = np.zeros((3, len(self.partners)))  # F_x, F_y, T_z of each trial
            if len(self._hrows):
                human[:, self._hrows] = self._act_humans(hx, hy, yaw, hvx, hvy, wz, on_error)
        if self._acting:
            rows = slice(None) if len(self._acting) == len(self.partners) else self._acting
            handles = zip(hx[rows].tolist(), hy[rows].tolist(), yaw[rows].tolist())
            velocities = zip(hvx[rows].tolist(), hvy[rows].tolist(), wz[rows].tolist())
            times, pushes = self.t[rows].tolist(), []
            push = pushes.append
            for act, t, pose, velocity, felt in zip(self._acts, times, handles, velocities, self._felt):
                try:
                    push(act(t, new(Pose, pose), new(Twist, velocity), felt))
                except Exception as exc:  # noqa: BLE001 - the trial fails, the batch goes on
                    row = self._acting[len(pushes)]
                    on_error(row, exc)
                    self._quit.append(row)
                    push(ZERO_WRENCH)
            acted = np.fromiter(chain.from_iterable(pushes), float, 3 * len(pushes)).reshape(-1, 3)
            human[:, rows] = acted.T
            self._felt = list(map(new, repeat(Wrench), (-acted).tolist()))  # what each hand feels next
            if self._quit:
                self._store_felt()
                for row in self._quit:
                    self.partners[row] = None
                self._index_partners()
        if lap:
            lap("partner")
        fhx, fhy, thz = human

        inputs = self._inputs
        torque = hand_torque(fhx, fhy, thz, rhx, rhy)
        inputs[self._trays] = np.concatenate([self.twist, human[0:2], torque[None]]).T  # its velocity unchanged
        inputs[self._grips, 0:3] = commanded.T
        bulk.set_space_bodies(self.space, _INPUT, self._input)
        _cp.cpSpaceStep(self._space, dt)
        self.t += dt

        self._state.clear()
        bulk.get_space_bodies(self.space, _STATE, self._state)
        state = np.frombuffer(self._state.float_buf()).reshape(-1, 6).T[:, self._trays]  # angle, x, y, vx, vy, w rows
        pose = state[_POSE]
        twist = state[3:6]

        due = reading_due(self.t, self.next_sensor_t)
        if np.count_nonzero(due):
            rgx, rgy = lever(c, s, self.grip_offset)
            applied = np.array(grip_wrench(self.mass, self.moment, dt, vx, vy, wz, *twist, fhx, fhy, thz, rhx, rhy, rgx, rgy))
            every = np.count_nonzero(due) == len(due)
            noisy = slice(None) if every and self._all_noisy else np.flatnonzero(due & self.noisy)
            if self._all_noisy and every:
                n = self._next_noise(noisy).T
                robot, sensed_human = n[0:3] - applied, human + n[3:6]
            else:
                robot, sensed_human = -applied, human.copy()
                if len(noisy):
                    n = self._next_noise(noisy).T
                    robot[:, noisy] = n[0:3] - applied[:, noisy]
                    sensed_human[:, noisy] = human[:, noisy] + n[3:6]
            rows = slice(None) if every else np.flatnonzero(due)
            self.robot_wrench[:, rows] = robot[:, rows]
            self.human_wrench[:, rows] = sensed_human[:, rows]
            self.force_t[rows] = self.t[rows]
            self.next_sensor_t[rows] += self.sensor_period[rows]
        self.pose, self.twist = pose, twist
        self._angles(on_error)
        if lap:
            lap("plant")

    def _dissolve(self) -> None:
        """The humans still in the batch act on their own from now on, each from where the batch left it."""
        self._store_felt()
        humans = self._humans
        felts = zip(humans.felt_x.tolist(), humans.felt_y.tolist(), humans.felt_t.tolist())
        for row, felt in zip(self._hrows.tolist(), felts):
            self.felt[row] = new(Wrench, felt)
        humans.keep(np.zeros(len(humans), dtype=bool))  # each partner takes its state
        self._batched[:] = False
        self._index_partners()

    def _act_humans(self, hx, hy, yaw, hvx, hvy, wz, on_error) -> np.ndarray:
        """The human batch's pushes, (3, rows of the batch), from the handle poses and twists TrayWorld passes."""
        hrows = self._hrows
        quit = []

        def failed(local, exc):
            row = int(hrows[local])
            on_error(row, exc)
            quit.append(local)

        if len(hrows) < len(self.partners):
            hx, hy, yaw, hvx, hvy, wz = (v[hrows] for v in (hx, hy, yaw, hvx, hvy, wz))
            c, s, t = self.cos[hrows], self.sin[hrows], self.t[hrows]
        else:
            c, s, t = self.cos, self.sin, self.t
        pushes = self._humans.act(t, hx, hy, yaw, c, s, hvx, hvy, wz, failed)
        if quit:  # a partner that raised pushes nothing from then on
            keep = np.ones(len(hrows), dtype=bool)
            keep[quit] = False
            self._humans.keep(keep)
            for local in quit:
                row = int(hrows[local])
                self.partners[row] = None
                self._batched[row] = False
            self._store_felt()
            self._index_partners()
        return pushes

    def _next_noise(self, rows) -> np.ndarray:
        """The six noise values of the next reading of each trial in `rows` (an index array, or every
        row), drawn in blocks per trial as TrayWorld draws them."""
        i = self.noise_i[rows]
        used_up = i >= NOISE_BLOCK
        if np.count_nonzero(used_up):
            for row in np.arange(len(self.lanes))[rows][used_up].tolist():
                world = self.worlds[self.lanes[row]]
                self.noise.blocks[self.noise_slot[row]] = noise_block(world.noise_rng, world.noise_scale)
                self.noise_i[row] = 0
            i = self.noise_i[rows]
        values = self.noise.blocks[self.noise_slot[rows], i]
        self.noise_i[rows] = i + 1  # (after the read: `i` may be a view of noise_i)
        return values

    def last_joined(self) -> None:
        """No more trials join: the parked trays leave the space, and so will those of trials that end
        (Chipmunk steps every body in it: a batch thinning out at its end stepped up to PARKED_MOST
        trays for nothing)."""
        self._parking = False
        if self._parked:
            for parts in self._parked:
                self._remove(parts)
            self._parked = []
            if len(self.lanes):
                self._order()

    def hand_back(self, dt: float) -> list:
        """Every active trial's tray goes back to its own TrayWorld, which steps on from where the
        batch left it (the same bodies and joints, moved to a space of their own whose last step
        was `dt`, so Chipmunk warm-starts the joints as it did here); its partner acts on its own.
        Returns the worlds, in row order; the batch is then empty."""
        if len(self._hrows):
            self._dissolve()
        self._store_felt()
        worlds = []
        rows = zip(self.lanes.tolist(), self.t.tolist(), self.pose.T.tolist(), self.twist.T.tolist(),
                   self.robot_wrench.T.tolist(), self.human_wrench.T.tolist(), self.force_t.tolist(),
                   self.next_sensor_t.tolist(), self.noise_i.tolist(), self.noise_slot.tolist(), self.felt)
        for lane, t, pose, twist, robot, human, force_t, next_sensor_t, noise_i, slot, felt in rows:
            world = self.worlds[lane]
            parts = self._parts[lane]
            self._remove(parts)
            self._parts[lane] = ()
            space = pymunk.Space()
            space.step(dt)  # an empty step: the joints' next step scales their cached impulses by dt / dt
            space.add(*parts)
            noise = self.noise.blocks[slot].tolist() if world.noise_rng is not None else None
            world.adopt(space, parts, t, Pose(*pose), Twist(*twist), felt, Wrench(*robot), Wrench(*human), force_t,
                        next_sensor_t, noise, noise_i)
            worlds.append(world)
        self.retire(np.zeros(len(self.lanes), dtype=bool))
        return worlds

    def close(self) -> None:
        """Empty the space while every part is alive (see TrayWorld._clear); the humans still in
        the batch take their state."""
        humans = getattr(self, "_humans", None)
        if humans is not None and len(humans):
            humans.sync()
        if self.space is not None:
            for parts in (*self._parts, *self._parked):
                if parts:
                    self.space.remove(*parts)
            self._parts, self._parked = [], []
            self.space = None
