"""The emulator's twin: the simulated tray and participant, stepped in the controller's period.

The tray is the simulated plant's own (`plant.tray.TrayWorld`): a pymunk body joined rigidly to
a kinematic robot grip. Here the grip follows the emulated TCP: every controller period its
twist is the TCP's speed in the task frame, so the adapter's own `speedL` commands move the tray,
and the simulated human (`plant.humans`) pushes at the handle. The wrenches the adapter reads
come from that physics, as a real tray's would:

- the tray's two sensors (sensor 0 robot side, 1 human side), each reading in its own frame
  mounted at yaw 0 on the tray, as `specs/hardware/*.yaml` mount them: sensor 0 reads the robot's
  push on the tray, sensor 1 the hand's push on the tray. A new reading is latched at
  `tray.sensor_rate` with `tray.sensor_noise` (the simulated tray's own latch and noise);
- the UR's TCP force: the tray's wrench on the grip, in the base frame.

A participant is assigned per trial (`assign`, the control port's `participant` op: the
experimenter's instruction card), drawn from the population as a simulated trial draws its
partner, with the plant's random stream seeded as a simulated trial of that seed seeds it (the
first child of `SeedSequence(seed)`, runtime/trial.py): the same seed gives the same participant.
The participant's clock starts (the grasp-now beep) when the adapter arms the UR watchdog, the
last step of its reset, after it has biased the sensors with no hand on the tray; each later
arming (the next trial) starts the assigned participant afresh. When the program ends (the trial
is over, or the arm was stopped) the participant lets go: both sensors and the TCP force read
zero. Until a participant holds the tray the twin leaves the emulator's wrenches alone.
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from ..goals import GoalLayout
from ..humans import Population, make_human
from ..kernel import compile_drivers
from ..partners import make_partner
from ..protocol import Pose, Twist
from ..tray import TrayParams, TrayWorld

TRAY_KEYS = ("sensor_noise", "sensor_torque_noise")  # what a twin's config may set of the tray


class Twin:
    """The tray and a simulated participant for one emulator; not thread-safe (the emulator's lock)."""

    def __init__(self, population: Mapping, subject="typical", seed: int = 0, tray: Mapping | None = None,
                 sensor_rate: float = 200.0, x_axis_yaw: float = 0.0, goals: Mapping | None = None):
        self.population = Population(population, label="twin population")
        unknown = sorted(set(tray or {}) - set(TRAY_KEYS))
        if unknown:
            raise ValueError(f"twin tray: unknown key {unknown[0]!r} (expected: {', '.join(TRAY_KEYS)})")
        self.tray = TrayParams(sensor_rate=float(sensor_rate), **{k: float(v) for k, v in (tray or {}).items()})
        layout = dict(goals or {})
        if "angles_deg" in layout:
            layout["angles_deg"] = tuple(layout["angles_deg"])
        self.goals = GoalLayout(**layout)
        self.c0, self.s0 = math.cos(x_axis_yaw), math.sin(x_axis_yaw)
        self.subject, self.seed = subject, seed
        self.population.values(subject)  # a subject the population does not have: refused now, not at a trial
        self.assignment: dict | None = None
        self.world: TrayWorld | None = None
        self.last_world: TrayWorld | None = None
        self._next: TrayWorld | None = None  # the assigned participant's world, not yet started
        self.trials = 0  # participants started
        self._armed = False
        self._release = False  # zero the wrenches at the next step: the participant let go
        self._force_t = -1.0

    # ---- the experimenter's card ----
    def assign(self, commitment: str | None = None, goal: str | None = None, subject=None, seed: int | None = None,
               kind: str = "human", profile: list | None = None) -> dict:
        """The next trial's participant: a simulated human of the population (`commitment`, `goal`,
        `subject`), or a scripted partner pushing toward `goal` with a force `profile` ([t s, N]
        points, as a trial config's `partner: {kind: scripted}`); ValueError (one line) for one that
        cannot be made."""
        if kind == "human" and commitment is None:
            raise ValueError("missing 'commitment'")
        if kind == "human" and profile is not None:
            raise ValueError("a profile is for kind scripted")
        if kind == "scripted" and (commitment is not None or subject is not None):
            raise ValueError("a scripted participant has a goal and a profile, no commitment or subject")
        assignment = {"kind": kind, "commitment": commitment, "goal": goal,
                      "subject": self.subject if subject is None else subject,
                      "seed": self.seed if seed is None else seed}
        if kind == "scripted":
            assignment["profile"] = profile
        self._next = self._make_world(assignment)  # checks it; built now, not inside a controller period
        compile_drivers()  # (and so are the laws' drivers, which would compile at their first use)
        self.assignment = assignment
        if self.world is not None:  # a participant holding the tray lets go
            self._let_go()
        self.world = None  # starts at the next arming of the watchdog (at once if it is armed)
        self._armed = False
        return dict(assignment)

    def _make_world(self, assignment: dict) -> TrayWorld:
        if assignment["kind"] == "scripted":
            partner = make_partner({"kind": "scripted", "goal": assignment["goal"], "profile": assignment["profile"]},
                                   self.goals, self.tray)
        else:
            config = {"kind": "human", "commitment": assignment["commitment"], "population": self.population,
                      "subject": assignment["subject"]}
            if assignment["goal"] is not None:
                config["goal"] = assignment["goal"]
            partner = make_human(config, self.goals, self.tray)
        rng = np.random.default_rng(np.random.SeedSequence(assignment["seed"]).spawn(2)[0])
        return TrayWorld(self.tray, self.goals, partner, rng)

    # ---- one controller period ----
    def step(self, controller, sensors: dict) -> bool | None:
        """Advance the tray by one period of `controller` (a SimController, already ticked) and
        write the wrenches it produces into `sensors` (id -> 6-vector) and the controller's
        external wrench. True when a new sensor reading is due; None while no participant holds
        the tray (the emulator's own wrenches and sensor rate apply)."""
        armed = controller.program_running and controller.watchdog is not None
        if armed and not self._armed and self.assignment is not None:
            if self.world is not None:
                self._let_go()
            self.world, self._next = self._next or self._make_world(self.assignment), None
            self._force_t = self.world.reset(Pose()).force_t  # the task origin: where the adapter anchors the tray
            self.trials += 1
        elif self._armed and not armed and self.world is not None:
            # The program ended (the trial is over, or the arm was stopped): the participant lets go,
            # so that the next trial's biases are taken with no hand on the tray.
            self._let_go()
        self._armed = armed
        world = self.world
        if world is None:
            if self._release:
                self._release = False
                for i in sensors:
                    sensors[i] = np.zeros(6)
                controller.external_wrench = np.zeros(6)
            return None
        speed = controller.speed
        vx, vy = self.c0 * speed[0] + self.s0 * speed[1], -self.s0 * speed[0] + self.c0 * speed[1]
        world.command(Twist(float(vx), float(vy), float(speed[5])))
        world.step(controller.period)
        sample = world.read()
        yaw = sample.pose.yaw
        c, s = math.cos(yaw), math.sin(yaw)
        # Task frame -> each sensor's frame (the tray's): sensor 0 reads the robot's push on the tray
        # (the reverse of the tray's on the grip), sensor 1 the hand's push.
        rx, ry, rt = sample.robot_wrench
        hx, hy, ht = sample.human_wrench
        sensors[0] = np.array([-(c * rx + s * ry), -(-s * rx + c * ry), 0.0, 0.0, 0.0, -rt])
        sensors[1] = np.array([c * hx + s * hy, -s * hx + c * hy, 0.0, 0.0, 0.0, ht])
        bx, by = self.c0 * rx - self.s0 * ry, self.s0 * rx + self.c0 * ry
        controller.external_wrench = np.array([bx, by, 0.0, 0.0, 0.0, rt])
        fresh = sample.force_t != self._force_t
        self._force_t = sample.force_t
        return fresh

    def _let_go(self) -> None:
        """The participant lets go of the tray: the wrenches read zero from the next step on; the
        world's last state is kept for `state`."""
        self.world.close()  # its pymunk space emptied now, not by the collector (see TrayWorld._clear)
        self.last_world, self.world, self._release = self.world, None, True

    def state(self) -> dict:
        """What the control port's `state` says of the twin: the assignment, and the tray and
        participant of the running trial, or else of the last one."""
        world = self.world or self.last_world
        out = {"assignment": self.assignment, "trials": self.trials, "running": self.world is not None}
        if world is not None:
            sample = world.read()
            partner = world.partner
            on = self.goals.at_goal(sample.pose.x, sample.pose.y)
            out.update(t=sample.t, pose=list(sample.pose), mode=getattr(partner, "mode", "scripted"),
                       on_goal=None if on is None else self.goals.names[on],
                       events=[list(e) for e in partner.events])
        return out


def make_twin(config: Mapping, sensor_rate: float) -> Twin:
    """The twin an emulator's `twin` option describes; ValueError (one line) for a bad one."""
    if not isinstance(config, Mapping):
        raise ValueError(f"twin: expected a mapping, got {type(config).__name__}")
    # x_axis_yaw and goals: as the hardware config's task_frame.x_axis_yaw and the trials' goals (default 0, the paper's)
    unknown = sorted(set(config) - {"population", "subject", "seed", "tray", "x_axis_yaw", "goals"})
    if unknown:
        raise ValueError(f"twin: unknown key {unknown[0]!r}")
    if "population" not in config:
        raise ValueError("twin: missing 'population'")
    seed = config.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2 ** 63:
        raise ValueError(f"twin: seed must be an integer in [0, 2^63), got {seed!r}")
    try:
        return Twin(sensor_rate=sensor_rate, **config)
    except TypeError as exc:  # a goal layout or tray value of the wrong type
        raise ValueError(f"twin: {exc}") from None


def participant_arg(name: str, value):
    """One argument of the control port's `participant` op, checked for its form (the twin
    checks its meaning: a goal of the layout, a subject of the population); ValueError otherwise."""
    if name == "commitment" and isinstance(value, str):
        return value
    if name == "goal" and (value is None or isinstance(value, str)):
        return value
    if name == "subject" and (value == "typical" or (isinstance(value, int) and not isinstance(value, bool))):
        return value
    if name == "seed" and isinstance(value, int) and not isinstance(value, bool) and 0 <= value < 2 ** 63:
        return value
    if name == "kind" and value in ("human", "scripted"):
        return value
    if name == "profile" and isinstance(value, list) and 0 < len(value) <= 1000 and all(
            isinstance(p, list) and len(p) == 2 and all(_finite(v) for v in p) for p in value):
        return value
    expected = {"commitment": "hard, soft or none", "goal": "a goal name (g1, ...) or null",
                "subject": "an integer or 'typical'", "seed": "an integer in [0, 2^63)",
                "kind": "human or scripted", "profile": "a list of at most 1000 [t s, force N] pairs of finite numbers"}[name]
    raise ValueError(f"participant: {name} must be {expected}, got {value!r}"[:200])


def _finite(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


PARTICIPANT_ARGS = ("commitment", "goal", "subject", "seed", "kind", "profile")


__all__ = ["Twin", "make_twin", "participant_arg", "PARTICIPANT_ARGS", "TRAY_KEYS"]
