"""The multi-rate loop: one clock, three rates.

Every control period (500 Hz): read the plant, filter new force readings (held between them),
recognise intent every `control_rate / intent_rate` periods (250 Hz; unrecorded, only the
readings the HLC reads), tick the high-level machine every `control_rate / hlc_rate` periods
(50 Hz), step the action force and the admittance, pass the twist through the safety
supervisor, command the plant, step it, record.

The loop owns time: t = k / control_rate. The machine's timers read this clock, never a wall
clock; on hardware the plant's `step` waits for the robot's fixed period.
"""

from __future__ import annotations

import gc
import math
from contextlib import contextmanager
from dataclasses import dataclass

from proactive_hri.plant.kernel import FLOATS, compile_drivers, driver, law
from proactive_hri.plant.protocol import Twist, new

from .admittance import Admittance
from .errors import ParameterError
from .filters import WrenchFilter
from .interface import RobotInterface
from .recorder import Recorder
from .safety import SafetySupervisor


class Clock:
    """The loop's time, as the machine and the robot interface read it (never a wall clock).

    The loop sets it before every HLC tick; calling it returns seconds since the trial's start.
    """

    __slots__ = ("t",)

    def __init__(self):
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


@dataclass(frozen=True)
class Rates:
    control: float
    intent: float
    hlc: float

    def __post_init__(self):
        for name in ("control", "intent", "hlc"):
            if not getattr(self, name) > 0:
                raise ParameterError(f"{name}_rate", f"{name}_rate must be > 0 Hz, got {getattr(self, name)}")
        for name in ("intent", "hlc"):
            ratio = self.control / getattr(self, name)
            if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
                raise ParameterError(("control_rate", f"{name}_rate"), f"control_rate / {name}_rate must be a whole number, "
                                     f"got {ratio:g}")

    @property
    def dt(self) -> float:
        return 1.0 / self.control

    @property
    def intent_every(self) -> int:
        return round(self.control / self.intent)

    @property
    def hlc_every(self) -> int:
        return round(self.control / self.hlc)


BEHAVIOUR_ABORT = "behaviour abort"  # the safety reason when the chart's own `abort_ramp` tripped the supervisor


@dataclass
class LoopEnd:
    reason: str  # "final", "goal site" (on a goal before the machine finished), "abort", "timeout", "no-grasp"
    t: float
    steps: int
    grasp_t: float | None
    safety_reason: str | None
    peak_stretch: float = 0.0  # N, largest planar |F_str| after the grasp, at the control rate


@dataclass
class Resume:
    """Where a run stands between two periods, for `ControlLoop.run` to go on from (the lock-step
    engine hands its last trials over; the parts -- admittance, action force, filters, safety,
    machine, plant -- hold their own state)."""
    k: int  # the next period
    filtered: tuple  # the filtered robot and human wrenches, held between readings (6)
    last_force_t: float | None  # the time of the last reading filtered
    intent: int | None
    human_active: bool
    peak2: float
    commanded: tuple  # the last twist commanded


@law
def stretch(frx, fry, frt, fhx, fhy, fht, c, s):
    """The stretch force F_str = F_H - F_R, F_R the robot's wrench on the tray (minus its sensor's
    reading), in the tray's frame (yaw's cos `c`, sin `s`): x, y, torque, and |F_str|^2 of x and y."""
    swx = fhx + frx
    swy = fhy + fry
    str_x = c * swx + s * swy
    str_y = c * swy - s * swx
    return str_x, str_y, fht + frt, str_x * str_x + str_y * str_y


@law
def peak(stretch2, peak2, grasped, ops):
    """The peak |F_str|^2 of the trial after this period's (counted from the grasp)."""
    higher = (stretch2 > peak2) & grasped
    return ops.where(higher, stretch2, peak2)


@law
def active(fx, fy, idle2):
    """The human acts: |F_H|^2 at least the idle force's square."""
    return fx * fx + fy * fy >= idle2


@law
def grasps(human2, grasp2):
    """The partner has grasped the tray: |F_H|^2 at least the grasp force's square (NaN grasps nothing)."""
    return human2 >= grasp2


@law
def ended_by(done, aborted, on_goal, tripped, ops):
    """How an HLC tick ends its trial: 1 its machine is final (not by its abort_ramp: the abort ends
    the trial once the ramp comes to rest); 2 the tray is on a goal site (`on_goal`, -1: none), which
    ends a trial by the protocol, not the controller, unless the safety has tripped; 0 it goes on."""
    running = ops.invert(aborted)
    final = done & running
    safe = ops.invert(tripped)
    placed = (on_goal >= 0) & safe
    site, on = 2, 0
    placed_end = ops.where(placed, site, on)
    by_chart = 1
    return ops.where(final, by_chart, placed_end)


ENDED_BY = (None, "final", "goal site")  # `ended_by`'s codes as LoopEnd's reasons


@contextmanager
def uncollected():
    """No garbage collection inside: for code that makes no cyclic garbage and must not pause (the
    loops), or that would have a collection walk every object alive again and again (building and
    running many trials); what is made inside is looked at once, by the first collection after.
    Nested uses leave collection off until the outermost ends."""
    collecting = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if collecting:
            gc.enable()


class ControlLoop:
    def __init__(
        self,
        plant,
        chart,
        rates: Rates,
        admittance: Admittance,
        interface: RobotInterface,
        robot_filter: WrenchFilter,
        human_filter: WrenchFilter,
        recognizer,
        safety: SafetySupervisor,
        idle_force: float,
        grasp_force: float,
        recorder: Recorder | None = None,
        clock: Clock | None = None,
    ):
        self.plant = plant
        self.chart = chart
        self.rates = rates
        self.admittance = admittance
        self.interface = interface
        self.robot_filter = robot_filter
        self.human_filter = human_filter
        self.recognizer = recognizer
        self.safety = safety
        self.idle_force = idle_force
        self.grasp_force = grasp_force
        self.recorder = recorder
        self.machine = None
        self.grasp_t: float | None = None
        self.state = 0  # the recorded state's index
        self._recorded_leaf = None
        self.k = 0
        self.commanded = (0.0, 0.0, 0.0)  # the last twist commanded, m/s, m/s, rad/s
        self.clock = clock or Clock()
        # Called with every `observe_every`-th period's row (COLUMNS, as a recorder keeps it; the last
        # period's too) and this loop, recorded or not: a live view's publisher. It must return at
        # once; the loop never waits on it.
        self.observer = None
        self.observe_every = 1

    def begin(self) -> None:
        """A run starts with no machine and no grasp, in the state the recorder calls "waiting for grasp"."""
        self.machine = self.grasp_t = None
        self.state = self.recorder.state_id("waiting for grasp") if self.recorder is not None else 0
        self._recorded_leaf = None  # the machine's leaf `state` was last taken from

    def hlc_tick(self, t: float, k: int, speed_to_goal: float, human2: float, intent, human_active: bool,
                 stretch: float, on_goal: int | None, peak2: float) -> LoopEnd | None:
        """The 50 Hz part of one trial (the lock-step engine's `_hlc` does it over its lanes): grasp
        detection (|F_H|^2 = `human2`), the machine's start or tick, and the end it decides;
        `speed_to_goal` as `RobotInterface.speed_to_goal` gives it, `stretch` the stretch force's magnitude."""
        iface = self.interface
        iface.on_goal = on_goal
        self.clock.t = t  # what the machine's timers and the interface read
        machine = self.machine
        if machine is None:
            if self.grasp_t is None:
                if not grasps.floats(human2, self.grasp_force * self.grasp_force):
                    return None
                self.grasp_t = t
                iface.log_grasp(t)
            iface.refresh(t, speed_to_goal, intent, human_active, stretch)
            machine = self.machine = self.chart.start(iface.bindings())  # the HLC starts at the grasp
        elif not machine.done:
            iface.refresh(t, speed_to_goal, intent, human_active, stretch)
            machine.tick()
        safety = self.safety
        if iface.aborted:
            safety.trip(t, BEHAVIOUR_ABORT)
        if self.recorder is not None:
            leaf = machine.leaf
            if leaf is not self._recorded_leaf:  # the state's index changes only with the leaf
                self._recorded_leaf = leaf
                self.state = self.recorder.state_id(leaf)
        if on_goal is None and not machine.done:  # (most ticks) nothing ends the trial
            return None
        how = ended_by.floats(machine.done, iface.aborted, -1 if on_goal is None else on_goal, safety.tripped, FLOATS)
        if not how:
            return None
        if on_goal is not None:
            iface.log_goal_reached(t, on_goal)
        return LoopEnd(ENDED_BY[how], t, k, self.grasp_t, safety.reason, math.sqrt(peak2))

    def run(self, duration: float, resume: Resume | None = None) -> LoopEnd:
        """Run until the machine ends the trial, the abort ramp comes to rest, or `duration`;
        from the start, or from where `resume` says a run stands."""
        # No garbage collection inside the loop: a collection of a large heap pauses for tens of
        # ms, longer than a 500 Hz period and than the UR watchdog's 20 ms. The loop makes no cycles.
        # Nor a driver compiled at its first use (a few ms each): all are compiled before the first period.
        compile_drivers()
        with uncollected():
            return self._run(duration, resume)

    @driver
    def _run(self, duration: float, resume: Resume | None) -> LoopEnd:
        plant, force, layout = self.plant, self.interface.force, self.interface.layout
        adm, safety, recognizer = self.admittance, self.safety, self.recognizer
        rf, hf = self.robot_filter, self.human_filter
        dt = self.rates.dt
        intent_every, hlc_every = self.rates.intent_every, self.rates.hlc_every
        rows = self.recorder.rows if self.recorder is not None else None
        extras = self.recorder.extras if self.recorder is not None else None
        scored = hasattr(recognizer, "last_scores")  # the recording keeps the LDA's scores too
        record_every = self.recorder.every if self.recorder is not None else 1
        observe, observe_every = self.observer, self.observe_every
        idle2 = self.idle_force * self.idle_force
        # A recogniser is a pure function of its sample, so a reading nothing reads need not be
        # computed in the loop: only those an HLC tick reads before the next replaces it (1 in 5 at
        # 250 Hz under a 50 Hz HLC). Recorded, the rows hold every reading: with every period
        # recorded, the rest are computed from the rows once the run ends (Recorder.fill_readings).
        every_reading = rows is not None and record_every != 1
        first_row = len(rows) if rows is not None else 0
        n_steps = int(round(duration / dt))
        end = None
        if resume is None:
            intent, human_active = None, False
            self.begin()
            frx = fry = frt = 0.0  # the filtered robot wrench, held between readings
            fhx = fhy = fht = 0.0  # the filtered human wrench
            commanded = self.commanded
            peak2 = 0.0
            last_force_t = None
        else:
            intent, human_active, peak2, last_force_t = resume.intent, resume.human_active, resume.peak2, resume.last_force_t
            frx, fry, frt, fhx, fhy, fht = resume.filtered
            commanded = new(Twist, resume.commanded)
            self.k = resume.k
        grasp_t = self.grasp_t
        # Bound methods and functions looked up once: the loop below runs 500 times per simulated second.
        read, command, advance = plant.read, plant.command, plant.step
        sample_ok, at_goal, direction = safety.sample_ok, layout.at_goal, layout.direction
        speed_to_goal = self.interface.speed_to_goal
        force_step, admittance_step = force.step, adm.step
        robot_update, human_update = rf.update, hf.update
        cos, sin = math.cos, math.sin
        k = self.k
        while k < n_steps:
            t = k * dt
            sample = read()
            _, pose, twist, robot_wrench, human_wrench, force_t = sample
            new_reading = force_t != last_force_t  # the 200 Hz sensor: filter it, hold it between
            if sample_ok(t, sample, new_reading) and new_reading:
                last_force_t = force_t
                frx, fry, frt = robot_update(force_t, robot_wrench)
                fhx, fhy, fht = human_update(force_t, human_wrench)
            x, y, yaw = pose
            c, s = cos(yaw), sin(yaw)
            str_x, str_y, str_t, stretch2 = stretch.floats(frx, fry, frt, fhx, fhy, fht, c, s)
            grasped = grasp_t is not None
            peak2 = peak.floats(stretch2, peak2, grasped, FLOATS)
            on_goal = at_goal(x, y)

            if k % intent_every == 0:
                human_active = active.floats(fhx, fhy, idle2)
                phase = k % hlc_every  # an HLC tick reads this reading if one falls before the next reading
                if every_reading or phase == 0 or phase > hlc_every - intent_every:
                    intent = recognizer((fhx, fhy, fht), pose, twist, (str_x, str_y, str_t))

            if k % hlc_every == 0 and end is None:
                end = self.hlc_tick(t, k, speed_to_goal(x, y, twist[0], twist[1]), fhx * fhx + fhy * fhy, intent,
                                    human_active, math.sqrt(stretch2), on_goal, peak2)
                grasp_t = self.grasp_t

            goal = force.goal
            tripped = safety.reason is not None
            if goal is not None and not tripped:
                ux, uy = direction(goal, x, y)
            else:
                ux = uy = 0.0
            fax, fay = force_step(ux, uy, on_goal is not None)
            vx, vy, wz = admittance_step(fax + frx, fay + fry, frt)
            if tripped:  # the abort ramp, within the acceleration limits
                scale = safety.scale(t)
                vx, vy, wz = adm.toward(commanded, (vx * scale, vy * scale, wz * scale))
            commanded = new(Twist, (vx, vy, wz))
            command(commanded)
            advance(dt)

            stop = end is not None or (tripped and safety.at_rest(t))
            recorded = rows is not None and (k % record_every == 0 or stop)
            observed = observe is not None and (k % observe_every == 0 or stop)
            if recorded or observed:
                row = (
                    t, x, y, yaw, twist[0], twist[1], twist[2], vx, vy, wz,
                    frx, fry, frt, fhx, fhy, fht, str_x, str_y, str_t,
                    force.ref_x, force.ref_y, fax, fay,
                    -1 if intent is None else intent, self.state,
                )
                if recorded:
                    rows.append(row)
                    extras.append((robot_wrench, human_wrench, recognizer.last_scores if scored else None, force_t))
                if observed:
                    observe(row, self)
            k += 1
            if stop:
                if end is None:
                    end = LoopEnd("abort", t, k, grasp_t, safety.reason, math.sqrt(peak2))
                break
        if rows is not None and not every_reading:
            self.recorder.fill_readings(first_row, recognizer, self.rates)
        self.k, self.commanded = k, commanded
        if end is None:
            end = LoopEnd("timeout" if grasp_t is not None else "no-grasp", k * dt, k, grasp_t, safety.reason,
                          math.sqrt(peak2))
        return end
