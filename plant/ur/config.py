"""The hardware config (`specs/hardware/ur10e.yaml`): read, checked, frozen.

Every key is known, typed and range-checked here; limits must not exceed the safety section,
which must not exceed the robot's capabilities, and every value that decides how soon the arm
stops is held to the bounds below (`check_stop_bounds`). A problem is one `HardwareConfigError`
naming the file, the line and column and the dotted key, raised before anything connects or moves.
"""

from __future__ import annotations

import ipaddress
import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

from proactive_hri.statecharts.source import SourceError, load_yaml

from ..errors import PlantConfigError
from .sensor_packet import read_key_file


class HardwareError(PlantConfigError):
    """Anything wrong before the robot moves: a bad config, an unreachable or wrong robot.

    A `ValueError` (a `PlantConfigError`, so a trial reports it as a config error: exit 2).
    `str()` is one line: file:line:col: key: what. `key` is the hardware config's dotted key;
    `PlantConfigError.key` stays None, as it names no key of the trial's `plant` section.
    """

    def __init__(self, message: str, path: str | None = None, key: str | None = None, line: int | None = None,
                 col: int | None = None):
        self.path, self.hardware_key, self.line, self.col, self.reason = path, key, line, col, message
        where = ""
        if path:
            where = f"{path}: "
            if line:
                where = f"{path}:{line}:{col}: " if col else f"{path}:{line}: "
        super().__init__(f"{where}{key + ': ' if key else ''}{message}", None)


class HardwareConfigError(HardwareError):
    """The hardware config file is wrong."""


# ---- bounds on every value that decides how, and how soon, the arm stops ----
# Past one is an error, never a warning: no value in a config can switch a stop off.
#
# PROMPT: no silence check may wait longer than this before it stops the arm (the UR watchdog,
# the robot's time stamp, the tray's sensor readings), and a fault stop (speedStop) must bring the
# arm to rest from limits.speed within it. A person's reaction time is 0.2-0.3 s (Murchison 1934,
# as behaviours/common.yaml cites it for action_gap): a stop later than a person could react has
# not protected them. At the shipped limits.speed (0.3 m/s) the arm travels 90 mm in that time.
PROMPT = 0.3  # s
# ABORT_RAMP: the abort ramp's longest time to rest (behaviours/common.yaml bounds abort_stop_time
# by it). The ramp commands ever smaller twists through speedL, which reaches each at
# limits.acceleration: that must let the arm follow the ramp from limits.speed.
ABORT_RAMP = 1.0  # s
# The RTDE rates (UR RTDE guide): an e-Series controller serves RTDE at up to 500 Hz (the paper's
# 500 Hz twist controller), a CB3 at 125 Hz; the checks count cycles of this period.
MIN_FREQUENCY, MAX_FREQUENCY = 125.0, 500.0  # Hz
# The UR watchdog (URScript rtde_set_watchdog(variable, min_frequency)): the controller stops the
# program when the command register is not written for 1 / min_frequency s. ur_rtde's default is
# 10 Hz; below 1 / PROMPT a dead client would leave the arm moving for longer than PROMPT.
MIN_WATCHDOG = 1.0 / PROMPT  # Hz
# speedStop(a) / URScript stopl(a): `a` is the tool deceleration in m/s^2 (ur_rtde's default 10).
# At least limits.speed / PROMPT (rest within PROMPT), and never gentler than limits.acceleration.
MIN_STOP_DECELERATION = 1.0  # m/s^2, also an absolute floor (the shipped limits.speed 0.3 m/s / PROMPT)
# The UR10e's reach (UR10e datasheet: 1300 mm): a workspace radius past it bounds nothing.
MAX_WORKSPACE_RADIUS = 1.3  # m


@dataclass(frozen=True)
class Capabilities:
    tool_speed: float
    tool_acceleration: float
    yaw_rate: float
    yaw_acceleration: float


@dataclass(frozen=True)
class Controller:
    min_version: tuple[int, ...]
    max_major: int


@dataclass(frozen=True)
class Robot:
    host: str
    model: str
    controller: Controller
    frequency: float
    connect_timeout: float
    capabilities: Capabilities


@dataclass(frozen=True)
class Safety:
    tool_speed: float
    tool_force: float


@dataclass(frozen=True)
class Limits:
    speed: float
    acceleration: float
    yaw_rate: float
    force: float
    workspace_radius: float
    stop_deceleration: float


@dataclass(frozen=True)
class TaskFrameConfig:
    origin: tuple[float, float] | None  # None: placed at reset so the tray is at the start pose
    x_axis_yaw: float
    start_tolerance: float
    plane_hold_gain: float
    plane_hold_speed: float


@dataclass(frozen=True)
class Tray:
    grip_offset: float
    handle_offset: float


@dataclass(frozen=True)
class ForceSpec:
    source: str  # "ur_tcp" | "udp" | "none"
    sensor: str | None = None
    sign: float = 1.0


@dataclass(frozen=True)
class SensorSpec:
    id: int
    yaw: float
    sign: float


@dataclass(frozen=True)
class SensorStream:
    bind: str
    port: int
    source: tuple[str, int]  # the Pi's (address, port): readings from anywhere else are refused
    rate: float
    stale_after: float
    bias_samples: int
    bias_timeout: float
    bias_request: bool
    sensors: dict  # name -> SensorSpec
    max_force: float  # N, per component: a reading past it is refused
    max_torque: float  # N m
    key_file: str | None = None
    key: bytes | None = field(default=None, repr=False)  # HMAC-SHA256 key read from key_file; never printed


@dataclass(frozen=True)
class Checks:
    stale_cycles: int
    overrun_factor: float


@dataclass(frozen=True)
class Beeps:
    enabled: bool
    frequency: float
    duration: float
    grasp_force: float


@dataclass(frozen=True)
class HardwareConfig:
    path: str
    robot: Robot
    safety: Safety
    limits: Limits
    task_frame: TaskFrameConfig
    tray: Tray
    forces: dict  # "robot" / "human" -> ForceSpec
    sensor_stream: SensorStream | None
    watchdog_min_frequency: float
    checks: Checks
    beeps: Beeps
    lines: "Positions"  # dotted key -> (line, column), for errors found later (connect time)

    @property
    def period(self) -> float:
        return 1.0 / self.robot.frequency

    def error(self, key: str, message: str, kind: type = HardwareError) -> HardwareError:
        return self.lines.error(kind, message, self.path, key)

    def with_host(self, host: str) -> "HardwareConfig":
        return replace(self, robot=replace(self.robot, host=host))


class Positions(dict):
    """Dotted key -> 1-based (line, column) of each key in the file; `overridden`: the dotted keys
    that overrides (a trial's plant.overrides, --host) set instead."""

    overridden: tuple = ()

    def error(self, kind: type, message: str, path: str, key: str, fallback: str | None = None) -> HardwareError:
        """`kind` at `key`'s place in the file (else `fallback`'s); for a value an override set, at
        no place in the file, saying so, and keyed `overrides.<key>` for the trial to locate."""
        origin = next((o for o in self.overridden if key == o or key.startswith(o + ".")), None)
        if origin is not None:
            error = kind(f"{message} (set by an override, not by this file)", path, key)
            error.key = f"overrides.{origin}"  # PlantConfigError.key: where in the trial's plant section
            return error
        return kind(message, path, key, *(self.get(key) or self.get(fallback) or (None, None)))


def _lines(node, prefix: str = "", out: dict | None = None) -> dict:
    """Dotted key -> 1-based (line, column) of each mapping key in a tree the located reader built."""
    out = Positions() if out is None else out
    if isinstance(node, dict):
        for key, value in node.items():
            dotted = f"{prefix}.{key}" if prefix else str(key)
            at = getattr(node, "at", None)
            if at is not None:
                where = at(key)
                out[dotted] = (where.line, where.col)
            _lines(value, dotted, out)
    return out


class _Reader:
    """Typed, checked access to one mapping of the config, with errors that say where."""

    def __init__(self, data, key: str, path: str, lines: dict):
        self.path, self.lines, self.key = path, lines, key
        if not isinstance(data, dict):
            raise self.error(key, f"expected a mapping, got {type(data).__name__}")
        self.data = data
        self.used: set[str] = set()

    def error(self, key: str, message: str) -> HardwareConfigError:
        return self.lines.error(HardwareConfigError, message, self.path, key, fallback=self.key)

    def _full(self, name: str) -> str:
        return f"{self.key}.{name}" if self.key else name

    def raw(self, name: str, default=...):
        self.used.add(name)
        if name not in self.data:
            if default is ...:
                raise self.error(self._full(name), "missing")
            return default
        return self.data[name]

    def number(self, name: str, default=..., *, minimum: float = 0.0, strict: bool = True) -> float:
        value = self.raw(name, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.error(self._full(name), f"expected a number, got {value!r}")
        if value < minimum or (strict and value == minimum):
            raise self.error(self._full(name), f"must be {'>' if strict else '>='} {minimum:g}, got {value!r}")
        return float(value)

    def integer(self, name: str, default=..., *, minimum: int = 0) -> int:
        value = self.raw(name, default)
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            raise self.error(self._full(name), f"expected an integer >= {minimum}, got {value!r}")
        return value

    def string(self, name: str, default=...) -> str:
        value = self.raw(name, default)
        if not isinstance(value, str) or not value:
            raise self.error(self._full(name), f"expected a non-empty string, got {value!r}")
        return value

    def boolean(self, name: str, default=...) -> bool:
        value = self.raw(name, default)
        if not isinstance(value, bool):
            raise self.error(self._full(name), f"expected true or false, got {value!r}")
        return value

    def sign(self, name: str, default=1.0) -> float:
        value = self.raw(name, default)
        if value not in (1, -1):
            raise self.error(self._full(name), f"expected 1.0 or -1.0, got {value!r}")
        return float(value)

    def section(self, name: str, default=...) -> "_Reader":
        return _Reader(self.raw(name, default), self._full(name), self.path, self.lines)

    def done(self) -> None:
        unknown = sorted(set(self.data) - self.used)
        if unknown:
            known = ", ".join(sorted(self.used))
            raise self.error(self._full(str(unknown[0])), f"unknown key (expected one of: {known})")


def parse_version(text: str) -> tuple[int, ...]:
    parts = str(text).strip().split(".")
    if not parts or not all(p.isdigit() for p in parts):
        raise ValueError(f"not a version: {text!r}")
    return tuple(int(p) for p in parts)


def load_hardware_config(path: str | Path, overrides: dict | None = None) -> HardwareConfig:
    """Read and check a hardware config. `overrides` (dotted keys, e.g. `robot.host`) win.

    Read by the one located YAML reader every config goes through: duplicate keys (a second
    `limits:` further down), alias bombs and over-deep nesting are errors with their line."""
    path = str(path)
    try:
        data = load_yaml(path)
    except SourceError as exc:
        where = exc.where  # no position: the file itself is missing or unreadable
        raise HardwareConfigError(exc.problem, path, line=where.line if where else None,
                                  col=where.col if where else None) from None
    if not isinstance(data, dict):  # before the overrides walk it as one
        what = "empty" if data is None else ("a list" if isinstance(data, list) else "a single value")
        raise HardwareConfigError(f"the file is {what}, not a hardware config (a mapping: robot:, safety:, limits:, ...)",
                                  path, line=1)
    lines = _lines(data)
    lines.overridden = tuple(overrides or ())
    for dotted, value in (overrides or {}).items():
        node = data
        *parents, last = dotted.split(".")
        for part in parents:
            if not isinstance(node.get(part), dict):
                node[part] = {}
            node = node[part]
        node[last] = value
    return _parse(data if data is not None else {}, path, lines)


def _port(reader: "_Reader", name: str) -> int:
    port = reader.integer(name, minimum=1)
    if port > 65535:
        raise reader.error(reader._full(name), f"expected a UDP port (1-65535), got {port}")
    return port


def _ipv4(reader: "_Reader", name: str) -> str:
    """An IPv4 address as written (never a name: looking one up would send a DNS query)."""
    value = reader.string(name)
    try:
        ipaddress.IPv4Address(value)
    except ValueError:
        raise reader.error(reader._full(name), f"expected an IPv4 address like 192.168.1.2, got {value!r}") from None
    return value


def _read_key(reader: "_Reader", name: str, config_path: str) -> bytes:
    """The HMAC key in the file `name` (relative to the config's folder); see `read_key_file`."""
    path = Path(name) if Path(name).is_absolute() else Path(config_path).parent / name
    try:
        return read_key_file(path)
    except ValueError as exc:
        raise reader.error("sensor_stream.key_file", str(exc)) from None


def _parse(data, path: str, lines: dict) -> HardwareConfig:
    top = _Reader(data, "", path, lines)

    r = top.section("robot")
    c = r.section("controller")
    try:
        min_version = parse_version(c.raw("min_version"))
    except ValueError as exc:
        raise c.error("robot.controller.min_version", str(exc)) from None
    controller = Controller(min_version, c.integer("max_major", minimum=1))
    c.done()
    k = r.section("capabilities")
    capabilities = Capabilities(*(k.number(f.name) for f in fields(Capabilities)))
    k.done()
    robot = Robot(r.string("host"), r.string("model"), controller, r.number("frequency"),
                  r.number("connect_timeout"), capabilities)
    r.done()

    s = top.section("safety")
    safety = Safety(s.number("tool_speed"), s.number("tool_force"))
    s.done()

    lim = top.section("limits")
    limits = Limits(*(lim.number(f.name) for f in fields(Limits)))
    lim.done()

    tf = top.section("task_frame")
    origin = tf.raw("origin", "start")
    if origin == "start":
        origin = None
    elif (isinstance(origin, list) and len(origin) == 2
          and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in origin)):
        origin = (float(origin[0]), float(origin[1]))
    else:
        raise tf.error("task_frame.origin", f"expected `start` or [x, y] in metres, got {origin!r}")
    yaw = tf.raw("x_axis_yaw", 0.0)
    if isinstance(yaw, bool) or not isinstance(yaw, (int, float)) or not math.isfinite(yaw):
        raise tf.error("task_frame.x_axis_yaw", f"expected an angle in rad, got {yaw!r}")
    task_frame = TaskFrameConfig(origin, float(yaw), tf.number("start_tolerance"),
                                 tf.number("plane_hold_gain", minimum=0.0, strict=False),
                                 tf.number("plane_hold_speed", minimum=0.0, strict=False))
    tf.done()

    t = top.section("tray")
    tray = Tray(t.number("grip_offset", minimum=0.0, strict=False), t.number("handle_offset", minimum=0.0, strict=False))
    t.done()

    stream = None
    if "sensor_stream" in data:
        ss = top.section("sensor_stream")
        sensors_reader = ss.section("sensors")
        sensors = {}
        for name in sensors_reader.data:
            one = sensors_reader.section(str(name))
            yaw_value = one.raw("yaw", 0.0)
            if isinstance(yaw_value, bool) or not isinstance(yaw_value, (int, float)) or not math.isfinite(yaw_value):
                raise one.error(f"sensor_stream.sensors.{name}.yaw", f"expected an angle in rad, got {yaw_value!r}")
            sensors[str(name)] = SensorSpec(one.integer("id"), float(yaw_value), one.sign("sign"))
            one.done()
            sensors_reader.used.add(name)
        ids = [spec.id for spec in sensors.values()]
        if len(set(ids)) != len(ids):
            raise ss.error("sensor_stream.sensors", f"sensor ids must differ, got {ids}")
        port = _port(ss, "port")
        bind = _ipv4(ss, "bind")
        allow_any = ss.boolean("allow_any_interface", False)
        if bind == "0.0.0.0" and not allow_any:
            raise ss.error("sensor_stream.bind", "0.0.0.0 listens on every interface this computer has (Wi-Fi too): "
                                                 "give the address on the sensor's network, or set "
                                                 "sensor_stream.allow_any_interface: true")
        src = ss.section("source")
        source = (_ipv4(src, "host"), _port(src, "port"))
        src.done()
        if source[0] == "0.0.0.0":
            raise src.error("sensor_stream.source.host", "expected the sensor computer's own address, got 0.0.0.0")
        key_file = ss.raw("key_file", None)
        key = None
        if key_file is not None:
            key_file = ss.string("key_file")
            key = _read_key(ss, key_file, path)
        stream = SensorStream(bind, port, source, ss.number("rate"), ss.number("stale_after"),
                              ss.integer("bias_samples"), ss.number("bias_timeout"), ss.boolean("bias_request", False),
                              sensors, ss.number("max_force"), ss.number("max_torque"), key_file, key)
        ss.done()

    fs = top.section("forces")
    forces = {}
    for side in ("robot", "human"):
        spec_reader = fs.section(side)
        key = f"forces.{side}"
        source = spec_reader.string("source")
        allowed = ("ur_tcp", "udp") if side == "robot" else ("udp", "none")
        if source not in allowed:
            raise spec_reader.error(f"{key}.source", f"expected one of {', '.join(allowed)}, got {source!r}")
        sensor = None
        if source == "udp":
            sensor = spec_reader.string("sensor")
            if stream is None:
                raise spec_reader.error(f"{key}.source", "`udp` needs a sensor_stream section")
            if sensor not in stream.sensors:
                raise spec_reader.error(f"{key}.sensor", f"no sensor {sensor!r} in sensor_stream.sensors "
                                                         f"(have: {', '.join(stream.sensors)})")
        forces[side] = ForceSpec(source, sensor, spec_reader.sign("sign"))
        spec_reader.done()
    fs.done()

    w = top.section("watchdog")
    watchdog = w.number("min_frequency")
    w.done()

    ch = top.section("checks")
    checks = Checks(ch.integer("stale_cycles", minimum=1), ch.number("overrun_factor", minimum=1.0))
    ch.done()

    b = top.section("beeps")
    beeps = Beeps(b.boolean("enabled"), b.number("frequency"), b.number("duration"), b.number("grasp_force"))
    b.done()
    top.done()

    config = HardwareConfig(path, robot, safety, limits, task_frame, tray, forces, stream, watchdog, checks, beeps,
                            lines)
    check_limits(config)
    return config


def _check_frequency(config: HardwareConfig) -> None:
    frequency = config.robot.frequency
    if not MIN_FREQUENCY <= frequency <= MAX_FREQUENCY:
        raise config.error("robot.frequency", f"{frequency!r} Hz is outside {MIN_FREQUENCY:g}-{MAX_FREQUENCY:g} Hz, "
                                              "the rates a UR controller serves RTDE at (e-Series 500 Hz, CB3 125 Hz)",
                           HardwareConfigError)


def check_stop_bounds(config: HardwareConfig) -> None:
    """Every value that decides how soon the arm stops within its bound (see PROMPT and the rest
    above): the first one past it is a HardwareConfigError at its line."""
    lim, frequency = config.limits, config.robot.frequency

    def fail(key: str, message: str):
        raise config.error(key, message, HardwareConfigError)

    _check_frequency(config)
    if config.watchdog_min_frequency < MIN_WATCHDOG - 1e-9:
        fail("watchdog.min_frequency", f"{config.watchdog_min_frequency!r} Hz is below 1 / {PROMPT:g} s: a dead "
                                       f"client would leave the arm moving for longer than {PROMPT:g} s")
    wanted = max(MIN_STOP_DECELERATION, lim.speed / PROMPT, lim.acceleration)
    if lim.stop_deceleration < wanted - 1e-9:
        fail("limits.stop_deceleration", f"{lim.stop_deceleration!r} m/s^2 is below {wanted!r} m/s^2, the least "
                                         f"that stops the arm from limits.speed ({lim.speed:g} m/s) within "
                                         f"{PROMPT:g} s, no gentler than limits.acceleration and at least "
                                         f"{MIN_STOP_DECELERATION:g}")
    follow = lim.speed / ABORT_RAMP
    if lim.acceleration < follow - 1e-9:
        fail("limits.acceleration", f"{lim.acceleration!r} m/s^2 is below {follow!r} m/s^2: the arm could not follow "
                                    f"the abort ramp from limits.speed ({lim.speed:g} m/s) to rest in {ABORT_RAMP:g} s")
    if lim.workspace_radius > MAX_WORKSPACE_RADIUS + 1e-12:
        fail("limits.workspace_radius", f"{lim.workspace_radius!r} m exceeds the UR10e's reach "
                                        f"({MAX_WORKSPACE_RADIUS:g} m): it would bound nothing")
    silent = config.checks.stale_cycles / frequency
    if silent > PROMPT + 1e-9:
        fail("checks.stale_cycles", f"{config.checks.stale_cycles} cycles at {frequency:g} Hz is {silent:g} s of a "
                                    f"stalled robot clock, longer than {PROMPT:g} s")
    stream = config.sensor_stream
    if stream is not None and stream.stale_after > PROMPT + 1e-12:
        fail("sensor_stream.stale_after", f"{stream.stale_after!r} s without a reading is longer than {PROMPT:g} s")


def check_limits(config: HardwareConfig, runtime_limits: dict | None = None) -> None:
    """limits <= safety <= capabilities, the watchdog within the control rate, and the runtime's
    own saturation (`runtime_limits`: speed, acceleration, yaw_rate) within the adapter's limits."""
    cap, safety, lim = config.robot.capabilities, config.safety, config.limits
    _check_frequency(config)  # before the watchdog is compared with it

    def over(key: str, value: float, bound_key: str, bound: float, unit: str):
        if value > bound + 1e-12:
            raise config.error(key, f"{value!r} {unit} exceeds {bound_key} = {bound!r} {unit}", HardwareConfigError)

    over("safety.tool_speed", safety.tool_speed, "robot.capabilities.tool_speed", cap.tool_speed, "m/s")
    over("limits.speed", lim.speed, "safety.tool_speed", safety.tool_speed, "m/s")
    over("limits.force", lim.force, "safety.tool_force", safety.tool_force, "N")
    over("limits.acceleration", lim.acceleration, "robot.capabilities.tool_acceleration", cap.tool_acceleration,
         "m/s^2")
    over("limits.stop_deceleration", lim.stop_deceleration, "robot.capabilities.tool_acceleration",
         cap.tool_acceleration, "m/s^2")
    over("limits.yaw_rate", lim.yaw_rate, "robot.capabilities.yaw_rate", cap.yaw_rate, "rad/s")
    over("watchdog.min_frequency", config.watchdog_min_frequency, "robot.frequency", config.robot.frequency, "Hz")
    check_stop_bounds(config)
    stream = config.sensor_stream
    if stream is not None and stream.stale_after <= 1.0 / stream.rate:
        raise config.error("sensor_stream.stale_after", f"{stream.stale_after!r} s is not longer than one sensor "
                                                         f"period (1 / rate = {1.0 / stream.rate!r} s)",
                           HardwareConfigError)
    for name, value in (runtime_limits or {}).items():
        bound = {"speed": lim.speed, "acceleration": lim.acceleration, "yaw_rate": lim.yaw_rate}.get(name)
        if bound is None:
            raise config.error("limits", f"unknown runtime limit {name!r} (expected speed, acceleration, yaw_rate)",
                               HardwareConfigError)
        if float(value) > bound + 1e-12:
            raise config.error(f"limits.{name}", f"the trial's {name} {float(value)!r} exceeds this limit ({bound!r})",
                               HardwareConfigError)


__all__ = ["HardwareConfig", "HardwareError", "HardwareConfigError", "load_hardware_config", "check_limits",
           "check_stop_bounds", "parse_version", "PROMPT", "ABORT_RAMP", "MIN_FREQUENCY", "MAX_FREQUENCY",
           "MIN_WATCHDOG", "MIN_STOP_DECELERATION", "MAX_WORKSPACE_RADIUS"]
