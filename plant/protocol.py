"""What the runtime sees of the world: the `Plant` protocol and its immutable `Sample`.

Frames and signs (the same for simulation and hardware):
- every pose, twist and wrench is planar and expressed in the *task frame*: the tray plane,
  origin at the tray's start pose, x toward the goals, yaw counter-clockwise;
- `pose`/`twist` are those of the tray centre;
- `robot_wrench` is what the robot-side sensor reads: the wrench the tray exerts *on the robot
  grip* (F_R^S of the paper's admittance law), torque about the grip point;
- `human_wrench` is the wrench the human exerts *on the tray* at the handle (F_H), torque about
  the handle point;
- `force_t` is the time stamp of the newest force reading: the force sensors run slower than
  the 500 Hz loop (200 Hz on the paper's tray), so the same reading is seen several times.
"""

from __future__ import annotations

from typing import NamedTuple, Protocol, runtime_checkable


class Pose(NamedTuple):
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0


class Twist(NamedTuple):
    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0


class Wrench(NamedTuple):
    fx: float = 0.0
    fy: float = 0.0
    tz: float = 0.0


ZERO_TWIST = Twist()
ZERO_WRENCH = Wrench()

# The 500 Hz paths build these as `new(Pose, (x, y, yaw))`: `tuple.__new__` skips the NamedTuple's
# Python-level `__new__` (about half the cost, paid several times every period).
new = tuple.__new__


class Sample(NamedTuple):
    t: float
    pose: Pose
    twist: Twist
    robot_wrench: Wrench
    human_wrench: Wrench
    force_t: float


@runtime_checkable
class Plant(Protocol):
    """A robot holding one end of the tray and whatever holds the other.

    The loop calls, every 500 Hz period: `read()`, then `command(twist)`, then `step(dt)`.
    In simulation `step` advances physics by `dt`; on hardware it waits for the period.
    `sensor_rate` is the rate (Hz) of its force readings; the runtime designs its filter for it.
    """

    sensor_rate: float

    def reset(self, start: Pose) -> Sample: ...

    def read(self) -> Sample: ...

    def command(self, twist: Twist) -> None: ...

    def step(self, dt: float) -> None: ...

    def close(self) -> None: ...


@runtime_checkable
class Partner(Protocol):
    """Whoever holds the human handle in simulation.

    `act` is called once per physics step, before the step, with what a person can sense at the
    handle: the time, the handle's position and velocity (task frame) and the wrench the tray
    exerts on the hand (the reaction to the previous `act`). It returns the wrench the hand
    applies to the tray. `events` is the partner's log of protocol events and decisions
    (`(t, name, detail)`), read by trial reports.
    """

    events: list[tuple[float, str, str]]

    def reset(self, goals: "list[tuple[float, float]]", rng) -> None: ...

    def act(self, t: float, handle: Pose, handle_velocity: Twist, felt: Wrench) -> Wrench: ...
