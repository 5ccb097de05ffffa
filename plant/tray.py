"""The simulated plant: a pymunk tray held by a robot grip at one short end and a partner at the other.

The robot grip is a kinematic body driven by the commanded twist and joined rigidly to the tray
(`PivotJoint` + `GearJoint`), like the paper's tray bolted to the UR's force sensor. The
robot-side sensor reading follows from Newton-Euler on the tray: whatever the grip did to the
tray is `m a - F_H` (and likewise for torque); the sensor reads its reaction. The partner's
wrench is applied at the handle. Both force readings are latched at the sensor rate (200 Hz on
the paper's tray), so the loop sees a slower force stream than its 500 Hz period.

Optional sensor noise (`TrayParams.sensor_noise`, N, and `sensor_torque_noise`, N m): each latched
reading of either sensor gets independent zero-mean Gaussian noise of that standard deviation per
channel (F_x, F_y, T_z). The draws come from a child stream spawned from the plant's rng
(`Generator.spawn`), so the partner's own draws are the same with or without noise; with both at
0 (the default) nothing is drawn and a trial is bit-identical to one without the option.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from math import cos, sin

import numpy as np
import pymunk
from pymunk._chipmunk import lib as _cp  # direct Chipmunk calls: half the cost of pymunk's properties

from .body_memory import ANGLE, F_X, F_Y, P_X, P_Y, TORQUE, V_X, V_Y, W, body_memory, clear_impulses
from .errors import PlantConfigError
from .goals import GoalLayout
from .kernel import driver, law
from .protocol import Partner, Pose, Sample, Twist, Wrench, ZERO_WRENCH, new


@dataclass(frozen=True)
class TrayParams:
    length: float = 0.61  # m (paper)
    width: float = 0.31  # m (paper)
    mass: float = 2.1  # kg (paper)
    grip_offset: float = 0.2275  # m, robot grip ahead of the centre (+x)
    handle_offset: float = 0.2275  # m, human handle behind the centre (-x)
    sensor_rate: float = 200.0  # Hz, force readings (paper: RFT60 streamed at 200 Hz)
    sensor_noise: float = 0.0  # N, std of Gaussian noise per force channel of each reading (0: noise-free)
    sensor_torque_noise: float = 0.0  # N m, std of Gaussian noise on each torque reading

    def __post_init__(self):
        for name in ("length", "width", "mass", "sensor_rate"):
            if not getattr(self, name) > 0:
                raise PlantConfigError(f"tray.{name} must be > 0, got {getattr(self, name)}", f"tray.{name}")
        for name in ("sensor_noise", "sensor_torque_noise"):
            if not getattr(self, name) >= 0:
                raise PlantConfigError(f"tray.{name} must be >= 0, got {getattr(self, name)}", f"tray.{name}")
        for name in ("grip_offset", "handle_offset"):
            if not 0 <= getattr(self, name) <= self.length / 2:
                raise PlantConfigError(f"tray.{name} must be within the tray (0 to {self.length / 2} m)", f"tray.{name}")


@law
def lever(c, s, offset):
    """The tray centre -> a point `offset` ahead of it along the tray (c, s: the yaw's cos and sin)."""
    return c * offset, s * offset


@law
def handle(x, y, vx, vy, wz, c, s, offset):
    """The lever from the tray centre to the handle, `offset` ahead of it along the tray (rhx, rhy),
    and the handle's position and velocity (hx, hy, hvx, hvy), from the centre's."""
    rhx, rhy = c * offset, s * offset
    return rhx, rhy, x + rhx, y + rhy, vx - wz * rhy, vy + wz * rhx


@law
def hand_torque(fhx, fhy, thz, rhx, rhy):
    """The torque about the tray centre of the hand's wrench at the handle."""
    return thz + rhx * fhy - rhy * fhx


@law
def reading_due(t, next_t):
    """A force reading is due, both sensors latch: the clock `t` has reached the next reading's time
    (within a picosecond: periods summed from a rate fall that much short of it)."""
    return t + 1e-12 >= next_t


@law
def grip_wrench(mass, moment, dt, vx, vy, wz, nvx, nvy, nwz, fhx, fhy, thz, rhx, rhy, rgx, rgy):
    """Newton-Euler on the tray over one step from (vx, vy, wz) to (nvx, nvy, nwz) under the hand's
    wrench at the handle: what the grip applied (force at the grip (rgx, rgy), torque about it)."""
    frx = mass * (nvx - vx) / dt - fhx
    fry = mass * (nvy - vy) / dt - fhy
    trz = moment * (nwz - wz) / dt - thz - (rhx * fhy - rhy * fhx) - (rgx * fry - rgy * frx)
    return frx, fry, trz


NOISE_BLOCK = 256  # sensor readings whose noise is drawn in one numpy call


def noise_block(rng, scale) -> np.ndarray:
    """The noise of the next NOISE_BLOCK readings: rows of (robot F_x, F_y, T_z, human F_x, F_y, T_z)."""
    return rng.standard_normal((NOISE_BLOCK, 6)) * np.asarray(scale)


def add_tray(space: pymunk.Space, tray: TrayParams, start: Pose):
    """Add a tray and the robot grip joined rigidly to it; return (tray body, grip body, parts).

    The tray has no shape: nothing collides with it, so trays of many trials can share a space."""
    body = pymunk.Body(tray.mass, _moment(tray))
    body.position = (start.x, start.y)
    body.angle = start.yaw
    grip = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    grip.position = _grip_at(tray, start)
    grip.angle = start.yaw
    pivot = pymunk.PivotJoint(grip, body, grip.position)
    gear = pymunk.GearJoint(grip, body, 0.0, 1.0)
    space.add(body, grip, pivot, gear)
    return body, grip, (body, grip, pivot, gear)


def reuse_tray(parts: tuple, tray: TrayParams, start: Pose) -> None:
    """Make the parts of a finished tray (as `add_tray` made them, still in their space) the tray
    `add_tray(space, tray, start)` would add: each field a new body and joint start with, set as
    they are set there (a body's position is set at angle 0, as a new body's is), the joints' warm
    start cleared (`clear_impulses`: only where `joints_layout_matches()`)."""
    body, grip, pivot, gear = parts
    body.mass = tray.mass
    body.moment = _moment(tray)
    for part, position in ((body, (start.x, start.y)), (grip, _grip_at(tray, start))):
        part.angle = 0.0
        part.position = position
        part.angle = start.yaw
        part.velocity, part.angular_velocity = (0.0, 0.0), 0.0
    pivot.anchor_a, pivot.anchor_b = grip.world_to_local(grip.position), body.world_to_local(grip.position)
    clear_impulses(pivot, gear)


def _moment(tray: TrayParams) -> float:
    return pymunk.moment_for_box(tray.mass, (tray.length, tray.width))


def _grip_at(tray: TrayParams, start: Pose) -> tuple[float, float]:
    c, s = math.cos(start.yaw), math.sin(start.yaw)
    return start.x + c * tray.grip_offset, start.y + s * tray.grip_offset


class TrayWorld:
    """A `Plant`: the tray, the robot grip and a simulated partner, in one pymunk space."""

    def __init__(self, tray: TrayParams, goals: GoalLayout, partner: Partner | None = None, rng=None):
        self.tray = tray
        self.goals = goals
        self.partner = partner
        self.rng = rng
        self._sensor_period = 1.0 / tray.sensor_rate
        # Started as `reset(Pose())` starts it, but its pymunk space is built when first commanded:
        # the lock-step engine moves the tray into a space of its own and never steps this one.
        self.space, self._parts, self._grip = None, (), None
        self._start(Pose())

    # ---- Plant protocol ----
    def reset(self, start: Pose) -> Sample:
        self._build(start)
        return self._start(start)

    def _build(self, start: Pose) -> None:
        """The tray and the robot's grip at `start`, in a space of their own."""
        self._clear()
        self.space = pymunk.Space()
        self.body, self.grip, self._parts = add_tray(self.space, self.tray, start)
        self._body, self._grip = body_memory(self.body), body_memory(self.grip)  # their state, in place
        # pymunk's Space.step checks the bodies once, then only manages callbacks and deferred
        # additions, which this world never has: after that first step, step Chipmunk directly.
        self.space.step(1e-9)
        self._space = self.space._space
        self.moment = self.body.moment

    def _start(self, start: Pose) -> Sample:
        """The clock, the state at `start`, the latched readings and the random streams, as a trial starts."""
        # Read every step: plain attributes, not the frozen dataclass's.
        self._mass, self._grip_offset, self._neg_handle_offset = self.tray.mass, self.tray.grip_offset, -self.tray.handle_offset
        self.t = 0.0
        self._pose = Pose(start.x, start.y, start.yaw)
        self._twist = Twist()
        self._felt = ZERO_WRENCH  # what the hand feels: the reaction to its last push
        self._sensed_robot = ZERO_WRENCH
        self._sensed_human = ZERO_WRENCH
        self._force_t = 0.0
        self._next_sensor_t = self._sensor_period
        self.reset_streams()
        self._noise = [] if self.noise_rng is not None else None
        self._noise_i = 0
        return self.read()

    def adopt(self, space, parts, t: float, pose: Pose, twist: Twist, felt: Wrench, sensed_robot: Wrench,
              sensed_human: Wrench, force_t: float, next_sensor_t: float, noise, noise_i: int) -> None:
        """Go on from a state stepped elsewhere (`plant.trays.TrayBatch.hand_back`): `parts` (tray,
        grip and their joints, as `add_tray` made them) in `space`, already stepped; the clock, the
        last pose and twist, what the hand feels, the latched readings, the noise block and its index."""
        self._clear()
        self.space, self._parts = space, parts
        self.body, self.grip = parts[0], parts[1]
        self._body, self._grip = body_memory(self.body), body_memory(self.grip)
        self._space = space._space
        self.moment = self.body.moment
        self.t, self._pose, self._twist, self._felt = t, pose, twist, felt
        self._sensed_robot, self._sensed_human, self._force_t = sensed_robot, sensed_human, force_t
        self._next_sensor_t = next_sensor_t
        self._noise, self._noise_i = noise, noise_i

    def reset_streams(self) -> None:
        """A trial's random streams, as every reset starts them: the sensor noise's child stream
        (`noise_rng`, None without noise), then the partner's reset on the plant's rng."""
        self.noise_rng = None
        self.noise_scale = (self.tray.sensor_noise, self.tray.sensor_noise, self.tray.sensor_torque_noise) * 2
        if self.tray.sensor_noise > 0 or self.tray.sensor_torque_noise > 0:
            parent = self.rng if self.rng is not None else np.random.default_rng(0)
            self.noise_rng = parent.spawn(1)[0]  # a child stream: the parent's (the partner's) draws are unchanged
        if self.partner is not None:
            self.partner.reset(list(self.goals.positions), self.rng)

    def read(self) -> Sample:
        return new(Sample, (self.t, self._pose, self._twist, self._sensed_robot, self._sensed_human, self._force_t))

    def command(self, twist: Twist) -> None:
        grip = self._grip
        if grip is None:  # used without a reset: the space is built at the start pose
            self._build(self._pose)
            grip = self._grip
        grip[V_X], grip[V_Y], grip[W] = twist

    @driver
    def step(self, dt: float) -> None:
        if self._grip is None:  # used without a reset: the space is built at the start pose
            self._build(self._pose)
        x, y, yaw = self._pose
        vx, vy, wz = self._twist
        c, s = cos(yaw), sin(yaw)
        rhx, rhy, hx, hy, hvx, hvy = handle(x, y, vx, vy, wz, c, s, self._neg_handle_offset)
        if self.partner is None:
            human = ZERO_WRENCH
        else:
            human = self.partner.act(self.t, new(Pose, (hx, hy, yaw)), new(Twist, (hvx, hvy, wz)), self._felt)
            fhx, fhy, thz = human
            self._felt = new(Wrench, (-fhx, -fhy, -thz))
            torque = hand_torque(fhx, fhy, thz, rhx, rhy)
            body = self._body
            body[F_X], body[F_Y], body[TORQUE] = fhx, fhy, torque

        _cp.cpSpaceStep(self._space, dt)
        self.t = t = self.t + dt

        body = self._body
        nvx, nvy, nwz = body[V_X], body[V_Y], body[W]
        self._pose = new(Pose, (body[P_X], body[P_Y], body[ANGLE]))
        self._twist = new(Twist, (nvx, nvy, nwz))

        due = reading_due(t, self._next_sensor_t)
        if due:
            fhx, fhy, thz = human
            rgx, rgy = lever(c, s, self._grip_offset)
            frx, fry, trz = grip_wrench(self._mass, self.moment, dt, vx, vy, wz, nvx, nvy, nwz, fhx, fhy, thz,
                                        rhx, rhy, rgx, rgy)
            # The sensor reads the tray's reaction on the robot.
            if self._noise is None:
                self._sensed_robot = new(Wrench, (-frx, -fry, -trz))
                self._sensed_human = human
            else:
                n = self._next_noise()
                self._sensed_robot = new(Wrench, (n[0] - frx, n[1] - fry, n[2] - trz))
                self._sensed_human = new(Wrench, (human[0] + n[3], human[1] + n[4], human[2] + n[5]))
            self._force_t = t
            self._next_sensor_t += self._sensor_period

    def _next_noise(self):
        """The six noise values (robot F_x, F_y, T_z, human F_x, F_y, T_z) of the next reading."""
        if self._noise_i >= len(self._noise):  # drawn in blocks: one numpy call per NOISE_BLOCK readings
            self._noise = noise_block(self.noise_rng, self.noise_scale).tolist()
            self._noise_i = 0
        self._noise_i += 1
        return self._noise[self._noise_i - 1]

    def close(self) -> None:
        self._clear()

    def _clear(self) -> None:
        """Empty the old space while every part is alive. Left to the garbage collector, pymunk's
        finalizers may free a body before its space, whose finalizer then aborts the process."""
        parts = getattr(self, "_parts", ())
        if parts:
            self.space.remove(*parts)
            self._parts = ()

    @property
    def sensor_rate(self) -> float:
        """Hz of the force readings (the runtime designs its filter for it)."""
        return self.tray.sensor_rate
