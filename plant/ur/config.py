"""The hardware config (`specs/hardware/ur10e.yaml`): read, checked, frozen.

Every key is known, typed and range-checked here; limits must not exceed the safety section,
which must not exceed the robot's capabilities. A problem is one `HardwareConfigError` naming
the file, the line and the dotted key, raised before anything connects or moves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from pathlib import Path

from proactive_hri.statecharts.source import SourceError, load_yaml

from ..errors import PlantConfigError


class HardwareError(PlantConfigError):
    """Anything wrong before the robot moves: a bad config, an unreachable or wrong robot.

    A `ValueError` (a `PlantConfigError`, so a trial reports it as a config error: exit 2).
    `str()` is one line: file:line: key: what. `key` is the hardware config's dotted key;
    `PlantConfigError.key` stays None, as it names no key of the trial's `plant` section.
    """

    def __init__(self, message: str, path: str | None = None, key: str | None = None, line: int | None = None):
        self.path, self.hardware_key, self.line, self.reason = path, key, line, message
        where = ""
        if path:
            where = f"{path}:{line}: " if line else f"{path}: "
        super().__init__(f"{where}{key + ': ' if key else ''}{message}", None)


class HardwareConfigError(HardwareError):
    """The hardware config file is wrong."""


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
    rate: float
    stale_after: float
    bias_samples: int
    bias_timeout: float
    bias_request: bool
    sensors: dict  # name -> SensorSpec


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
    lines: dict  # dotted key -> line, for errors found later (connect time)

    @property
    def period(self) -> float:
        return 1.0 / self.robot.frequency

    def error(self, key: str, message: str, kind: type = HardwareError) -> HardwareError:
        return kind(message, self.path, key, self.lines.get(key))

    def with_host(self, host: str) -> "HardwareConfig":
        return replace(self, robot=replace(self.robot, host=host))


def _lines(node, prefix: str = "", out: dict | None = None) -> dict:
    """Dotted key -> 1-based line of each mapping key in a tree the located reader built."""
    out = {} if out is None else out
    if isinstance(node, dict):
        for key, value in node.items():
            dotted = f"{prefix}.{key}" if prefix else str(key)
            at = getattr(node, "at", None)
            if at is not None:
                out[dotted] = at(key).line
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
        return HardwareConfigError(message, self.path, key, self.lines.get(key) or self.lines.get(self.key))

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
        where = exc.where  # no position: the file itself is missing or unreadable (its message names it)
        message = exc.message if where else exc.message.removeprefix(f"{path}: ")
        raise HardwareConfigError(message, path, line=where.line if where else None) from None
    lines = _lines(data)
    for dotted, value in (overrides or {}).items():
        node = data
        *parents, last = dotted.split(".")
        for part in parents:
            if not isinstance(node.get(part), dict):
                node[part] = {}
            node = node[part]
        node[last] = value
    return _parse(data if data is not None else {}, path, lines)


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
        port = ss.integer("port", minimum=1)
        if port > 65535:
            raise ss.error("sensor_stream.port", f"expected a UDP port (1-65535), got {port}")
        stream = SensorStream(ss.string("bind"), port, ss.number("rate"), ss.number("stale_after"), ss.integer("bias_samples"),
                              ss.number("bias_timeout"), ss.boolean("bias_request", False), sensors)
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


def check_limits(config: HardwareConfig, runtime_limits: dict | None = None) -> None:
    """limits <= safety <= capabilities, the watchdog within the control rate, and the runtime's
    own saturation (`runtime_limits`: speed, acceleration, yaw_rate) within the adapter's limits."""
    cap, safety, lim = config.robot.capabilities, config.safety, config.limits

    def over(key: str, value: float, bound_key: str, bound: float, unit: str):
        if value > bound + 1e-12:
            raise config.error(key, f"{value:g} {unit} exceeds {bound_key} = {bound:g} {unit}", HardwareConfigError)

    over("safety.tool_speed", safety.tool_speed, "robot.capabilities.tool_speed", cap.tool_speed, "m/s")
    over("limits.speed", lim.speed, "safety.tool_speed", safety.tool_speed, "m/s")
    over("limits.force", lim.force, "safety.tool_force", safety.tool_force, "N")
    over("limits.acceleration", lim.acceleration, "robot.capabilities.tool_acceleration", cap.tool_acceleration,
         "m/s^2")
    over("limits.stop_deceleration", lim.stop_deceleration, "robot.capabilities.tool_acceleration",
         cap.tool_acceleration, "m/s^2")
    over("limits.yaw_rate", lim.yaw_rate, "robot.capabilities.yaw_rate", cap.yaw_rate, "rad/s")
    over("watchdog.min_frequency", config.watchdog_min_frequency, "robot.frequency", config.robot.frequency, "Hz")
    stream = config.sensor_stream
    if stream is not None and stream.stale_after <= 1.0 / stream.rate:
        raise config.error("sensor_stream.stale_after", f"{stream.stale_after:g} s is not longer than one sensor "
                                                         f"period (1 / rate = {1.0 / stream.rate:g} s)",
                           HardwareConfigError)
    for name, value in (runtime_limits or {}).items():
        bound = {"speed": lim.speed, "acceleration": lim.acceleration, "yaw_rate": lim.yaw_rate}.get(name)
        if bound is None:
            raise config.error("limits", f"unknown runtime limit {name!r} (expected speed, acceleration, yaw_rate)",
                               HardwareConfigError)
        if float(value) > bound + 1e-12:
            raise config.error(f"limits.{name}", f"the trial's {name} {float(value):g} exceeds this limit ({bound:g})",
                               HardwareConfigError)


__all__ = ["HardwareConfig", "HardwareError", "HardwareConfigError", "load_hardware_config", "check_limits",
           "parse_version"]
