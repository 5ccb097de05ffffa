"""The hardware config (`specs/hardware/ur10e.yaml`): read, checked, frozen.

Every key is declared once here (`HARDWARE`: its type, bounds and meaning), which the loader reads
by and `proactive check` and the JSON Schema are made from; limits must not exceed the safety section,
which must not exceed the robot's capabilities, and every value that decides how soon the arm
stops is held to the bounds below (`check_stop_bounds`). A problem is one `HardwareConfigError`
naming the file, the line and column and the dotted key, raised before anything connects or moves.
"""

from __future__ import annotations

import ipaddress
import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

from proactive_hri.config.fields import AnyOf, Bool, Field, Int, ListOf, Map, Num, Str
from proactive_hri.config.source import SourceError, load_yaml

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


NAME = r"[A-Za-z_][A-Za-z0-9_]*"
IPV4 = r"[0-9]{1,3}(\.[0-9]{1,3}){3}"


def _section(doc: str, **fields: Field) -> Map:
    return Map(doc, fields, required=tuple(k for k, f in fields.items() if not f.nullable))

# ---- the declaration: every key, its type, its bounds and what it means ----
# The one place the hardware config is declared: the loader below reads each key by it, and `proactive check`,
# `proactive schema --kind hardware` (specs/schemas/hardware.json) and editors get it from here. Generous
# ceilings (100 m/s, 10,000 N) keep a typo from being a number; the bounds that decide how soon the arm stops
# are the constants above, and the loader checks those (`_HELD`) with their reasons.
HARDWARE = Map("a UR e-Series arm, its safety settings and the tray's sensors", {
    "robot": _section(
        "the arm",
        host=Str("its address", max_length=255), model=Str("what `get robot model` answers", max_length=100),
        controller=_section("the PolyScope versions accepted", min_version=Str(pattern=r"[0-9]+(\.[0-9]+)*"),
                            max_major=Int(minimum=1, maximum=1000)),
        frequency=Num("the RTDE rate a UR serves (e-Series 500 Hz, CB3 125 Hz)", unit="Hz",
                      minimum=MIN_FREQUENCY, maximum=MAX_FREQUENCY),
        connect_timeout=Num(unit="s", above=0.0, maximum=600.0),
        capabilities=_section("what the arm can do", tool_speed=Num(unit="m/s", above=0.0, maximum=100.0),
                              tool_acceleration=Num(unit="m/s^2", above=0.0, maximum=10_000.0),
                              yaw_rate=Num(unit="rad/s", above=0.0, maximum=100.0),
                              yaw_acceleration=Num(unit="rad/s^2", above=0.0, maximum=10_000.0))),
    "safety": _section("the robot's own safety configuration", tool_speed=Num(unit="m/s", above=0.0, maximum=100.0),
                       tool_force=Num(unit="N", above=0.0, maximum=10_000.0)),
    "limits": _section("what the adapter lets the runtime command",
                       speed=Num(unit="m/s", above=0.0, maximum=100.0),
                       acceleration=Num("speedL's acceleration; at least limits.speed / 1 s, so the arm follows the "
                                        "abort ramp", unit="m/s^2", above=0.0, maximum=10_000.0),
                       yaw_rate=Num(unit="rad/s", above=0.0, maximum=100.0),
                       force=Num(unit="N", above=0.0, maximum=10_000.0),
                       workspace_radius=Num("at most the UR10e's reach (datasheet: 1300 mm)", unit="m", above=0.0,
                                            maximum=MAX_WORKSPACE_RADIUS),
                       stop_deceleration=Num("speedStop's deceleration: the arm at rest from limits.speed within "
                                             f"{PROMPT:g} s, no gentler than limits.acceleration",
                                             unit="m/s^2", minimum=MIN_STOP_DECELERATION,
                                             maximum=10_000.0)),
    "task_frame": _section(
        "the tray plane in the robot's base frame",
        origin=AnyOf(options=(Str(enum=("start",)), ListOf(item=Num(unit="m", minimum=-100.0, maximum=100.0),
                                                           min_items=2, max_items=2)), nullable=True),
        x_axis_yaw=Num(unit="rad", minimum=-7.0, maximum=7.0, nullable=True),
        start_tolerance=Num(unit="m", above=0.0, maximum=10.0),
        plane_hold_gain=Num(unit="1/s", minimum=0.0, maximum=1000.0),
        plane_hold_speed=Num(unit="m/s", minimum=0.0, maximum=10.0)),
    "tray": _section("where the grip and the handle are", grip_offset=Num(unit="m", minimum=0.0, maximum=5.0),
                     handle_offset=Num(unit="m", minimum=0.0, maximum=5.0)),
    "forces": _section(
        "where each wrench comes from",
        robot=Map(fields={"source": Str(enum=("ur_tcp", "udp")), "sensor": Str(max_length=100),
                          "sign": Num(minimum=-1.0, maximum=1.0)}, required=("source",)),
        human=Map(fields={"source": Str(enum=("udp", "none")), "sensor": Str(max_length=100),
                          "sign": Num(minimum=-1.0, maximum=1.0)}, required=("source",))),
    "sensor_stream": Map("the tray's force sensors streamed over UDP; readings count only from `source`", {
        "bind": Str("this computer's IPv4 address on the sensor network (0.0.0.0 needs allow_any_interface)",
                    max_length=15, pattern=IPV4),
        "allow_any_interface": Bool("let `bind` be 0.0.0.0: every interface of this computer"),
        "port": Int(minimum=1, maximum=65535),
        "source": Map("the sensor computer: readings from any other address or port are refused", {
            "host": Str("its IPv4 address", max_length=15, pattern=IPV4),
            "port": Int("the port it sends from", minimum=1, maximum=65535)}, required=("host", "port")),
        "key_file": Str("a file (owner-only) holding the hex key every reading's HMAC-SHA256 is made with",
                        max_length=4096, nullable=True),
        "max_force": Num("a reading's force component past this is refused", unit="N", above=0.0, maximum=100_000.0),
        "max_torque": Num("a reading's torque component past this is refused", unit="N m", above=0.0,
                          maximum=10_000.0),
        "rate": Num(unit="Hz", above=0.0, maximum=100_000.0),
        "stale_after": Num("s without a reading before the arm stops", unit="s", above=0.0,
                           maximum=PROMPT),
        "bias_samples": Int(minimum=0, maximum=1_000_000), "bias_timeout": Num(unit="s", above=0.0, maximum=600.0),
        "bias_request": Bool(),
        "sensors": Map("sensor name -> its id, mounting yaw and sign", extra=Map(fields={
            "id": Int(minimum=0, maximum=255), "yaw": Num(unit="rad", minimum=-7.0, maximum=7.0),
            "sign": Num(minimum=-1.0, maximum=1.0)}, required=("id", "sign")), key_pattern=NAME, max_keys=16),
    }, required=("bind", "port", "source", "rate", "stale_after", "bias_samples", "bias_timeout", "sensors",
                 "max_force", "max_torque"), nullable=True),
    "watchdog": _section("the UR's own watchdog", min_frequency=Num(
        f"the arm stops when no command arrives for 1 / min_frequency s: at most {PROMPT:g} s", unit="Hz",
        minimum=round(MIN_WATCHDOG, 6), maximum=MAX_FREQUENCY)),
    "checks": _section("the adapter's checks every cycle", stale_cycles=Int(
                           f"cycles of a stalled robot clock before the arm stops: at most {PROMPT:g} s of "
                           "them", minimum=1, maximum=round(PROMPT * MAX_FREQUENCY)),
                       overrun_factor=Num(above=1.0, maximum=1000.0)),
    "beeps": _section("the paper's three beeps", enabled=Bool(), frequency=Num(unit="Hz", above=0.0, maximum=20_000.0),
                      duration=Num(unit="s", above=0.0, maximum=10.0), grasp_force=Num(unit="N", above=0.0,
                                                                                         maximum=1000.0)),
}, required=("robot", "safety", "limits", "task_frame", "tray", "forces", "watchdog", "checks", "beeps"))

# The declared bounds that check_limits and check_stop_bounds hold, saying why (a bound past them stops the arm too
# late, or exceeds another key): the reader leaves these sides to them and refuses only what is not > 0 there.
_HELD = {
    "robot.frequency": ("minimum", "maximum"), "watchdog.min_frequency": ("minimum", "maximum"),
    "limits.stop_deceleration": ("minimum",), "limits.workspace_radius": ("maximum",),
    "sensor_stream.stale_after": ("maximum",), "checks.stale_cycles": ("maximum",),
}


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
    """Typed, checked access to one mapping of the config, by its declaration (`HARDWARE`), with errors
    that say where. The parser below asks for each key in turn and builds the frozen config from them."""

    def __init__(self, data, key: str, path: str, lines: dict, declared: Map):
        self.path, self.lines, self.key, self.declared = path, lines, key, declared
        if not isinstance(data, dict):
            raise self.error(key, f"expected a mapping, got {type(data).__name__}")
        self.data = data
        self.used: set[str] = set()

    def error(self, key: str, message: str) -> HardwareConfigError:
        return self.lines.error(HardwareConfigError, message, self.path, key, fallback=self.key)

    def _full(self, name: str) -> str:
        return f"{self.key}.{name}" if self.key else name

    def field(self, name: str) -> Field:
        declared = self.declared.fields.get(name) or self.declared.extra
        assert declared is not None, f"the parser reads {self._full(name)}, which HARDWARE does not declare"
        return declared

    def raw(self, name: str, default=...):
        assert default is ... or name not in self.declared.required, f"{self._full(name)} is declared required"
        self.field(name)
        self.used.add(name)
        if name not in self.data:
            if default is ...:
                raise self.error(self._full(name), "missing")
            return default
        return self.data[name]

    def bounded(self, name: str, value, upper: bool = True):
        """`value` within the declared bounds of `name` (but for the sides `_HELD` leaves to the limit checks)."""
        declared, full = self.field(name), self._full(name)
        held = _HELD.get(full, ())
        low, strict = (declared.above, True) if declared.above is not None else (declared.minimum, False)
        if "minimum" in held:
            low, strict = 0.0, True
        if low is not None and (value < low or (strict and value == low)):
            raise self.error(full, f"must be {'>' if strict else '>='} {low:g}, got {value!r}")
        if upper and "maximum" not in held and declared.maximum is not None and value > declared.maximum:
            raise self.error(full, f"must be <= {declared.maximum:g}, got {value!r}")
        return value

    def number(self, name: str, default=...) -> float:
        value = self.raw(name, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.error(self._full(name), f"expected a number, got {value!r}")
        return float(self.bounded(name, value))

    def angle(self, name: str, default=0.0) -> float:
        value = self.raw(name, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.error(self._full(name), f"expected an angle in rad, got {value!r}")
        return float(self.bounded(name, value))

    def integer(self, name: str, default=..., upper: bool = True) -> int:
        value = self.raw(name, default)
        low = self.field(name).minimum
        if isinstance(value, bool) or not isinstance(value, int) or (low is not None and value < low):
            raise self.error(self._full(name), f"expected an integer >= {low:g}, got {value!r}")
        return self.bounded(name, value, upper)

    def string(self, name: str, default=...) -> str:
        value = self.raw(name, default)
        if not isinstance(value, str) or not value:
            raise self.error(self._full(name), f"expected a non-empty string, got {value!r}")
        longest = self.field(name).max_length
        if len(value) > longest:
            raise self.error(self._full(name), f"is {len(value)} characters long, at most {longest} allowed")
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
        return _Reader(self.raw(name, default), self._full(name), self.path, self.lines, self.field(name))

    def done(self) -> None:
        unknown = sorted(set(self.data) - self.used)
        if unknown:
            known = ", ".join(sorted(self.declared.fields))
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
    port = reader.integer(name, upper=False)
    highest = reader.field(name).maximum
    if port > highest:
        raise reader.error(reader._full(name), f"expected a UDP port (1-{highest}), got {port}")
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
    top = _Reader(data, "", path, lines, HARDWARE)

    r = top.section("robot")
    c = r.section("controller")
    try:
        min_version = parse_version(c.raw("min_version"))
    except ValueError as exc:
        raise c.error("robot.controller.min_version", str(exc)) from None
    controller = Controller(min_version, c.integer("max_major"))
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
    task_frame = TaskFrameConfig(origin, tf.angle("x_axis_yaw"), tf.number("start_tolerance"),
                                 tf.number("plane_hold_gain"), tf.number("plane_hold_speed"))
    tf.done()

    t = top.section("tray")
    tray = Tray(t.number("grip_offset"), t.number("handle_offset"))
    t.done()

    stream = None
    if "sensor_stream" in data:
        ss = top.section("sensor_stream")
        sensors_reader = ss.section("sensors")
        sensors = {}
        for name in sensors_reader.data:
            one = sensors_reader.section(str(name))
            sensors[str(name)] = SensorSpec(one.integer("id"), one.angle("yaw"), one.sign("sign", ...))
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
        allowed = spec_reader.field("source").enum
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
    checks = Checks(ch.integer("stale_cycles"), ch.number("overrun_factor"))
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
