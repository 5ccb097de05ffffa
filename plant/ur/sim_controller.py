"""The emulator's robot: a UR controller reduced to what ur_rtde's control script relies on.

It keeps the tool pose and speed, the RTDE input and output variables, the safety state, the
watchdog, and runs the main loop of ur_rtde's `rtde_control` script once per controller period:

- `input_int_register_0` is the command; `output_int_register_0` is the script state
  (1 = ready, 2 = done with the command);
- real-time commands (speedL, speedJ, servo*, force mode, ...) are processed every period and
  leave the state at ready; any other command runs once, signals done and waits for the client's
  clear command (0) before the next;
- `speedL` (10) moves the tool with the commanded twist, reached at the commanded acceleration;
  `speedStop` (15), `stopScript` (255), a protective or emergency stop, or the watchdog firing
  bring it to rest at `stop_deceleration`; the watchdog (`rtde_set_watchdog`, action *stop*) stops
  the program when its input variable is not written for 1 / min_frequency seconds;
- a client that dies leaves the last twist running, as on the real robot: only the watchdog
  stops it.

Not thread-safe by itself: the emulator calls every method under one lock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

# Script commands (ur_rtde's RobotCommand types).
NO_CMD = 0
ZERO_FT_SENSOR = 8
SPEEDL = 10
SPEED_STOP = 15
PROTECTIVE_STOP = 31
STOPL = 33
SET_WATCHDOG = 35
WATCHDOG = 99
STOP_SCRIPT = 255
# Commands the script processes every period without the done/clear handshake.
REALTIME = frozenset({24, 11, 9, 10, 6, 25, 26, 27, 38, 58, 66, 67, 68, 69, 70, 71})

READY, DONE = 1, 2

# What the emulated arm does at most, whatever a speedL asks (chosen: beyond any speed a UR's safety
# configuration allows, so that the emulated pose stays finite under any command).
MAX_TOOL_SPEED = 5.0  # m/s
MAX_TOOL_ROTATION = 2 * math.pi  # rad/s
MAX_TOOL_ACCELERATION = 1000.0  # m/s^2

# robot_status_bits / safety_status_bits / modes (RTDE guide).
STATUS_POWER_ON, STATUS_PROGRAM_RUNNING = 1 << 0, 1 << 1
SAFETY_NORMAL, SAFETY_PROTECTIVE, SAFETY_EMERGENCY = 1 << 0, 1 << 2, 1 << 7
SAFETY_MODE_NORMAL, SAFETY_MODE_PROTECTIVE_STOP, SAFETY_MODE_ROBOT_EMERGENCY_STOP = 1, 3, 7
ROBOT_MODE_RUNNING = 7
RUNTIME_STOPPED, RUNTIME_PLAYING, RUNTIME_PAUSED = 1, 2, 4


def rotvec_to_matrix(r) -> np.ndarray:
    r = np.asarray(r, dtype=float)
    angle = float(np.linalg.norm(r))
    if angle < 1e-12:
        return np.eye(3)
    k = r / angle
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * kx + (1 - math.cos(angle)) * kx @ kx


def matrix_to_rotvec(m: np.ndarray) -> np.ndarray:
    cos = max(-1.0, min(1.0, (np.trace(m) - 1) / 2))
    angle = math.acos(cos)
    if angle < 1e-12:
        return np.zeros(3)
    if math.pi - angle < 1e-6:  # near pi: axis from the symmetric part
        axis = np.sqrt(np.maximum((np.diag(m) + 1) / 2, 0))
        i = int(np.argmax(axis))
        for j in range(3):
            if j != i and m[i, j] + m[j, i] < 0:
                axis[j] = -axis[j]
        return axis / np.linalg.norm(axis) * angle
    axis = np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]]) / (2 * math.sin(angle))
    return axis * angle


def _capped(v: np.ndarray, bound: float) -> np.ndarray:
    """`v` scaled down to norm `bound` if longer (a controller never drives past its limits)."""
    norm = math.sqrt(sum(float(x) * float(x) for x in v))  # Python floats: no overflow warning at 1e200
    return v * (bound / norm) if norm > bound else v


def _approach(current: np.ndarray, target: np.ndarray, max_step: float) -> np.ndarray:
    delta = target - current
    norm = float(np.linalg.norm(delta))
    if norm <= max_step or norm == 0.0:
        return target.copy()
    return current + delta * (max_step / norm)


@dataclass
class SimController:
    period: float = 0.002
    start_pose: tuple = (0.6, 0.0, 0.3, 0.0, math.pi, 0.0)  # base frame, tool z down
    stop_deceleration: float = 10.0  # m/s^2 (and rad/s^2) to rest on any stop
    version: tuple = (5, 11, 1, 108318)

    t: float = 0.0
    pose: np.ndarray = field(init=False)
    speed: np.ndarray = field(init=False)
    external_wrench: np.ndarray = field(init=False)  # injected, base frame, at the TCP
    ft_bias: np.ndarray = field(init=False)
    inputs: dict = field(default_factory=dict)  # RTDE input variable -> value
    input_times: dict = field(default_factory=dict)  # RTDE input variable -> last write (t)
    out_int: list = field(default_factory=lambda: [0] * 48)
    out_double: list = field(default_factory=lambda: [0.0] * 48)
    program_running: bool = False
    executing_cmd: bool = False
    reg_offset: int = 0
    speeding: bool = False
    speed_target: np.ndarray = field(init=False)
    speed_acceleration: float = 0.25
    protective_stop: bool = False
    emergency_stop: bool = False
    watchdog: tuple | None = None  # (variable, min_frequency)
    log: list = field(default_factory=list)  # (t, event) for tests and the console
    commands_seen: dict = field(default_factory=dict)  # command -> count

    def __post_init__(self):
        self.pose = np.array(self.start_pose, dtype=float)
        self.speed = np.zeros(6)
        self.speed_target = np.zeros(6)
        self.external_wrench = np.zeros(6)
        self.ft_bias = np.zeros(6)

    # ---- events from the network side ----
    def write_inputs(self, values: dict) -> None:
        self.inputs.update(values)
        for name in values:
            self.input_times[name] = self.t

    def start_program(self, script: str) -> None:
        """A program arrived on the script port: ur_rtde's control script starts running."""
        self.reg_offset = 24 if "reg_offset_int = 24" in script else 0
        self.program_running = True
        self.executing_cmd = False
        self.speeding = False
        self.watchdog = None
        self.out_int[self.reg_offset] = READY
        self._event("program started")

    def stop_program(self, why: str) -> None:
        if self.program_running:
            self._event(f"program stopped: {why}")
        self.program_running = False
        self.speeding = False
        self.watchdog = None

    def trigger_protective_stop(self) -> None:
        self.protective_stop = True
        self.speeding = False
        self._event("protective stop")

    def trigger_emergency_stop(self) -> None:
        self.emergency_stop = True
        self.stop_program("emergency stop")
        self._event("emergency stop")

    def clear_stops(self) -> None:
        self.protective_stop = False
        self.emergency_stop = False
        self._event("stops cleared")

    # ---- one controller period ----
    def tick(self) -> None:
        self.t += self.period
        self._check_watchdog()
        if self.program_running:
            self._run_script_step()
        self._move()

    def _check_watchdog(self) -> None:
        if self.watchdog is None or not self.program_running:
            return
        variable, min_frequency = self.watchdog
        last = self.input_times.get(variable, -math.inf)
        if self.t - last > 1.0 / min_frequency + 1e-9:
            self.stop_program(f"watchdog: {variable} not updated for {self.t - last:.3f} s")

    def _reg_int(self, i: int) -> int:
        return int(self.inputs.get(f"input_int_register_{i + self.reg_offset}", 0))

    def _reg_double(self, i: int) -> float:
        return float(self.inputs.get(f"input_double_register_{i + self.reg_offset}", 0.0))

    def _run_script_step(self) -> None:
        state = self.reg_offset
        cmd = self._reg_int(0)
        if cmd in REALTIME:
            self._process(cmd)
            self.out_int[state] = READY
        elif cmd == NO_CMD:
            self.executing_cmd = False
            self.out_int[state] = READY
        elif not self.executing_cmd:
            self.executing_cmd = True
            self._process(cmd)
            if cmd != STOP_SCRIPT:
                self.out_int[state] = DONE

    def _process(self, cmd: int) -> None:
        self.commands_seen[cmd] = self.commands_seen.get(cmd, 0) + 1
        if cmd == SPEEDL:
            if not (self.protective_stop or self.emergency_stop):
                target = np.array([self._reg_double(i) for i in range(6)])
                self.speed_target = np.concatenate([_capped(target[:3], MAX_TOOL_SPEED),
                                                    _capped(target[3:], MAX_TOOL_ROTATION)])
                self.speed_acceleration = min(max(self._reg_double(6), 1e-3), MAX_TOOL_ACCELERATION)
                self.speeding = True
        elif cmd in (SPEED_STOP, STOPL):
            self.speeding = False
            a = self._reg_double(0)  # 0 (or nonsense): the controller's own deceleration
            self.speed_acceleration = min(a, MAX_TOOL_ACCELERATION) if a > 0 else self.stop_deceleration
            self._event(f"speed stop at {self.speed_acceleration:g} m/s^2")
        elif cmd == ZERO_FT_SENSOR:
            self.ft_bias = self.external_wrench.copy()
        elif cmd == PROTECTIVE_STOP:
            self.trigger_protective_stop()
        elif cmd == SET_WATCHDOG:
            variable = f"input_int_register_{self.reg_offset}"
            self.watchdog = (variable, max(self._reg_double(0), 1e-3))
            self.input_times[variable] = self.t
            self._event(f"watchdog set: {variable} at >= {self.watchdog[1]:g} Hz")
        elif cmd == STOP_SCRIPT:
            self.stop_program("stopScript")

    def _move(self) -> None:
        halted = not self.program_running or self.protective_stop or self.emergency_stop
        moving = self.speeding and not halted
        target = self.speed_target if moving else np.zeros(6)
        accel = self.stop_deceleration if halted else self.speed_acceleration
        step = accel * self.period
        self.speed[:3] = _approach(self.speed[:3], target[:3], step)
        self.speed[3:] = _approach(self.speed[3:], target[3:], step)
        self.pose[:3] += self.speed[:3] * self.period
        rotation = rotvec_to_matrix(self.speed[3:] * self.period) @ rotvec_to_matrix(self.pose[3:])
        self.pose[3:] = matrix_to_rotvec(rotation)

    # ---- what the RTDE outputs read ----
    def robot_status_bits(self) -> int:
        return STATUS_POWER_ON | (STATUS_PROGRAM_RUNNING if self.program_running else 0)

    def safety_status_bits(self) -> int:
        if self.emergency_stop:
            return SAFETY_EMERGENCY
        if self.protective_stop:
            return SAFETY_PROTECTIVE
        return SAFETY_NORMAL

    def safety_mode(self) -> int:
        if self.emergency_stop:
            return SAFETY_MODE_ROBOT_EMERGENCY_STOP
        if self.protective_stop:
            return SAFETY_MODE_PROTECTIVE_STOP
        return SAFETY_MODE_NORMAL

    def runtime_state(self) -> int:
        if not self.program_running:
            return RUNTIME_STOPPED
        return RUNTIME_PAUSED if self.protective_stop else RUNTIME_PLAYING

    def output(self, name: str):
        """The value of one RTDE output variable, shaped as its type."""
        if name == "timestamp":
            return self.t
        if name in ("actual_TCP_pose", "target_TCP_pose"):
            return list(self.pose)
        if name in ("actual_TCP_speed", "target_TCP_speed"):
            return list(self.speed)
        if name in ("actual_TCP_force", "ft_raw_wrench"):
            return list(self.external_wrench - self.ft_bias)
        if name == "robot_status_bits":
            return self.robot_status_bits()
        if name == "safety_status_bits":
            return self.safety_status_bits()
        if name in ("safety_mode", "safety_status"):
            return self.safety_mode()
        if name == "robot_mode":
            return ROBOT_MODE_RUNNING
        if name == "runtime_state":
            return self.runtime_state()
        if name in ("speed_scaling", "target_speed_fraction"):
            return 1.0
        if name == "joint_mode":
            return [255] * 6  # JOINT_RUNNING_MODE
        if name.startswith("output_int_register_"):
            return self.out_int[int(name.rsplit("_", 1)[1])]
        if name.startswith("output_double_register_"):
            return self.out_double[int(name.rsplit("_", 1)[1])]
        if name.startswith("input_"):
            return self.inputs.get(name)
        return None  # zero of its type

    def _event(self, text: str) -> None:
        self.log.append((round(self.t, 6), text))
        del self.log[:-200]
