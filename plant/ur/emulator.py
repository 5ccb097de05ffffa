"""A loopback emulator of a UR e-Series controller's RTDE (30004), dashboard (29999) and script
(30003) ports, good enough that the real ur_rtde control and receive interfaces connect to it.

It serves from its own process (`EmulatorProcess`): ur_rtde's constructors hold the GIL, so a
server in the client's process would never get to answer. A JSON-lines control port (30100 by
default) lets tests and the console inject forces, trigger a protective or emergency stop, drop
the link, stream the tray's sensor readings over UDP, and read the emulator's state. Ports are
`port_base` + the UR's own; ur_rtde only connects to the standard ones, so run several emulators
at once on different loopback addresses (127.0.0.2, ...) rather than port bases.

It serves loopback addresses only, unless told `allow_remote` (`--allow-remote`): its script and
control ports would let anyone on the network drive it. `faults` make it fail the way a real
controller does, for tests of the adapter's error paths (see `FAULTS`).
"""

from __future__ import annotations

import ipaddress
import gc
import json
import math
import os
import socket
import socketserver
import struct
import subprocess
import sys
import threading
import time
from dataclasses import asdict, dataclass

import numpy as np

from proactive_hri.config.errors import InputError

from . import rtde_wire as wire
from .sensor_packet import pack_reading, parse_bias_request, read_key_file
from .sim_controller import SimController
from .twin import PARTICIPANT_ARGS, make_twin, participant_arg

RTDE_PORT, DASHBOARD_PORT, SCRIPT_PORT, CONTROL_PORT = 30004, 29999, 30003, 30100
SENSOR_IDS = (0, 1)  # the tray's robot-side and human-side sensors

# How the emulated controller can fail ur_rtde's constructors, as a real one does.
FAULTS = {
    "local_mode": "the pendant is in local control: `is in remote control` answers false and programs "
                  "sent to the script port are ignored",
    "refuse_script": "programs sent to the script port are ignored, so ur_rtde's control script never starts",
    "registers_in_use": "the RTDE input registers are held by another client (setup answers IN_USE)",
    "outputs_not_found": "the controller does not know the receive interface's output variables (NOT_FOUND)",
}


@dataclass
class EmulatorOptions:
    host: str = "127.0.0.1"
    port_base: int = 0
    frequency: float = 500.0
    version: tuple = (5, 11, 1, 108318)
    robot_model: str = "UR10"
    serial_number: str = "20205500001"
    start_pose: tuple = (0.6, 0.0, 0.3, 0.0, math.pi, 0.0)
    stop_deceleration: float = 10.0
    sensor_rate: float = 200.0
    sensor_target: tuple | None = None  # (host, port) for the tray's UDP wrench stream
    sensor_source_port: int = 5006  # the stream is sent from (host, this port), as a Pi sends from its own
    sensor_key_file: str | None = None  # sign every reading with the key in this file (HMAC-SHA256)
    quiet: bool = True
    allow_remote: bool = False  # serve (and stream sensors to) a non-loopback address
    faults: tuple = ()  # names from FAULTS
    twin: dict | None = None  # the simulated tray and participant (twin.py): population, subject, seed, tray
    parent_pid: int | None = None  # exit when this process is gone (a killed test run leaves no server)

    def port(self, standard: int) -> int:
        return self.port_base + standard


def _zero(type_name: str):
    fmt = wire.TYPE_FORMATS[type_name]
    if fmt[0].isdigit():
        return [0] * int(fmt[0])
    return False if fmt == "?" else 0


class _RtdeSession:
    """One RTDE client connection: recipes, and whether its output stream has started."""

    def __init__(self, sock: socket.socket, emulator: "Emulator"):
        self.sock = sock
        self.emulator = emulator
        self.output_names: list[str] = []
        self.output_types: list[str] = []
        self.output_struct: struct.Struct | None = None
        self.output_every = 1
        self.inputs: dict[int, tuple[list[str], list[str], struct.Struct]] = {}
        self.started = False
        self.send_lock = threading.Lock()

    def send(self, data: bytes) -> None:
        with self.send_lock:
            self.sock.sendall(data)

    def handle(self, kind: int, payload: bytes) -> None:
        """Answer one message; BadRequest (the handler drops the connection) for one that is not
        what ur_rtde sends."""
        em = self.emulator
        if kind != wire.DATA_PACKAGE:
            em.note(f"RTDE request {chr(kind)!r}")
        if kind == wire.REQUEST_PROTOCOL_VERSION:
            _size(payload, 2, "a protocol version request")
            (version,) = struct.unpack(">H", payload)
            self.send(wire.message(kind, bytes([1 if version in (1, 2) else 0])))
        elif kind == wire.GET_URCONTROL_VERSION:
            _size(payload, 0, "a controller version request")
            self.send(wire.message(kind, struct.pack(">IIII", *em.options.version)))
        elif kind in (wire.SETUP_OUTPUTS, wire.SETUP_INPUTS) and payload.count(b",") >= MAX_RECIPE:
            raise BadRequest(f"a recipe of more than {MAX_RECIPE} variables")
        elif kind == wire.SETUP_OUTPUTS:
            if len(payload) < 8:
                raise BadRequest(f"an output setup of {len(payload)} bytes has no frequency")
            (frequency,) = struct.unpack(">d", payload[:8])
            if not 0.0 < frequency <= em.options.frequency:  # NaN fails too
                raise BadRequest(f"output frequency {frequency!r} is outside (0, {em.options.frequency:g}] Hz")
            names = wire.split_names(payload[8:])
            types = [wire.output_type(n) or "NOT_FOUND" for n in names]
            if "outputs_not_found" in em.options.faults and "robot_status_bits" in names:
                types = ["NOT_FOUND" if n == "robot_status_bits" else t for n, t in zip(names, types)]
            em.note(f"output recipe at {frequency:g} Hz: {names}")
            if "NOT_FOUND" not in types:
                self.output_names, self.output_types = names, types
                self.output_struct = wire.recipe_struct(types)
                self.output_every = max(1, round(em.options.frequency / frequency))
            self.send(wire.message(kind, bytes([1]) + ",".join(types).encode()))
        elif kind == wire.SETUP_INPUTS:
            names = wire.split_names(payload)
            types = [wire.input_type(n) or "NOT_FOUND" for n in names]
            if "registers_in_use" in em.options.faults:
                types = ["IN_USE" if "register" in n else t for n, t in zip(names, types)]
            recipe = len(self.inputs) + 1
            if recipe > 255:
                raise BadRequest("more than 255 input recipes")
            if "NOT_FOUND" in types or "IN_USE" in types:
                recipe = 0
            else:
                self.inputs[recipe] = (names, types, wire.recipe_struct(types))
            self.send(wire.message(kind, bytes([recipe]) + ",".join(types).encode()))
        elif kind == wire.START:
            _size(payload, 0, "a start request")
            self.started = self.output_struct is not None or bool(self.inputs)
            self.send(wire.message(kind, bytes([1 if self.started else 0])))
        elif kind == wire.PAUSE:
            _size(payload, 0, "a pause request")
            self.started = False
            self.send(wire.message(kind, bytes([1])))
        elif kind == wire.DATA_PACKAGE:
            if not payload or payload[0] not in self.inputs:
                raise BadRequest(f"a data package for recipe {payload[0] if payload else None}, which was not set up")
            names, types, st = self.inputs[payload[0]]
            _size(payload, 1 + st.size, f"a data package of recipe {payload[0]}")
            scalars = st.unpack(payload[1:])
            if not all(math.isfinite(v) for v in scalars):
                raise BadRequest(f"a data package of recipe {payload[0]} with a non-finite value")
            em.write_inputs(dict(zip(names, wire.regroup(types, scalars))))
        else:
            raise BadRequest(f"unknown RTDE message type {kind}")

    def package(self, controller: SimController) -> bytes:
        values = []
        for name, type_name in zip(self.output_names, self.output_types):
            v = controller.output(name)
            values.append(_zero(type_name) if v is None else v)
        body = self.output_struct.pack(*wire.flatten(values))
        return wire.message(wire.DATA_PACKAGE, bytes([1]) + body)


def _recv_exact(sock: socket.socket, n: int) -> bytes:
    buf = b""
    while len(buf) < n:
        chunk = sock.recv(n - len(buf))
        if not chunk:
            raise ConnectionError("closed")
        buf += chunk
    return buf


MAX_RECIPE = 1000  # variables in one recipe: the controller's reply lists a type for each, in one message


def _shut(sock) -> None:
    try:
        sock.shutdown(socket.SHUT_RDWR)
    except OSError:
        pass


class BadRequest(ValueError, InputError):
    """A request the emulator refuses: answered with an error (or, on a binary port, its connection
    dropped) and logged in one line; the emulator carries on."""


def _size(payload: bytes, want: int, what: str) -> None:
    if len(payload) != want:
        raise BadRequest(f"{what} of {len(payload)} bytes (expected {want})")


class _Server(socketserver.ThreadingTCPServer):
    allow_reuse_address = True
    daemon_threads = True

    def __init__(self, address, handler, emulator, name: str):
        self.emulator, self.name = emulator, name
        super().__init__(address, handler)

    def handle_error(self, request, client_address):
        """Whatever a handler did not expect: one line, not socketserver's traceback."""
        exc = sys.exc_info()[1]
        self.emulator.refuse(self.name, f"{type(exc).__name__}: {exc}")


class _Handler(socketserver.BaseRequestHandler):
    server: _Server

    def setup(self):
        self.emulator: Emulator = self.server.emulator
        self.request.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.emulator.register(self.request)
        if not self.emulator.accepting():  # the link is down: the connection dies at once
            self.request.shutdown(socket.SHUT_RDWR)

    def finish(self):
        self.emulator.unregister(self.request)


class _RtdeHandler(_Handler):
    def handle(self):
        session = _RtdeSession(self.request, self.emulator)
        self.emulator.add_session(session)
        try:
            while True:
                size, kind = wire.HEADER.unpack(_recv_exact(self.request, wire.HEADER.size))
                if size < wire.HEADER.size:
                    raise BadRequest(f"a message whose size {size} is less than its header")
                session.handle(kind, _recv_exact(self.request, size - wire.HEADER.size))
        except BadRequest as exc:  # a binary protocol cannot be answered in words: the connection goes
            self.emulator.refuse("rtde", str(exc))
        except (ConnectionError, OSError):
            pass
        finally:
            self.emulator.remove_session(session)


MAX_LINE = 65536  # bytes of one dashboard command or control request


class _DashboardHandler(_Handler):
    def handle(self):
        f = self.request.makefile("rwb", buffering=0)
        try:
            f.write(b"Connected: Universal Robots Dashboard Server\n")
            while True:
                line = f.readline(MAX_LINE)
                if not line:
                    break
                if not line.endswith(b"\n") and len(line) >= MAX_LINE:
                    self.emulator.refuse("dashboard", f"a command longer than {MAX_LINE} bytes")
                    f.write(b"could not understand: command too long\n")
                    break
                command = line.decode("utf-8", "replace").strip()
                reply = self.emulator.dashboard(command)
                f.write((reply + "\n").encode())
                if command == "quit":
                    break
        except (ConnectionError, OSError):
            pass


MAX_SCRIPT = 1 << 20  # bytes: ur_rtde's control script is some 30 kB


class _ScriptHandler(_Handler):
    def handle(self):
        buf = b""
        try:
            while True:
                chunk = self.request.recv(65536)
                if not chunk:
                    break
                buf += chunk
                head = buf.lstrip()[:4]
                if len(head) == 4 and head not in (b"def ", b"sec "):
                    self.emulator.refuse("script", f"not a program (it begins {head!r}, not def or sec)")
                    break
                if len(buf) > MAX_SCRIPT:
                    self.emulator.refuse("script", f"a program longer than {MAX_SCRIPT} bytes")
                    break
                if b"\nend" in buf and buf.rstrip().endswith(b"end"):
                    self.emulator.run_script(buf.decode("utf-8", "replace"))
                    buf = b""
        except (ConnectionError, OSError):
            pass


class _ControlHandler(socketserver.StreamRequestHandler):
    def handle(self):
        emulator = self.server.emulator
        while True:
            line = self.rfile.readline(MAX_LINE)
            if not line:
                break
            too_long = not line.endswith(b"\n") and len(line) >= MAX_LINE
            try:
                if too_long:
                    raise BadRequest(f"a request longer than {MAX_LINE} bytes")
                reply = {"ok": True, **(emulator.control(parse_request(line)) or {})}
            except Exception as exc:  # noqa: BLE001 - a bad request is answered, never fatal
                why = str(exc) if isinstance(exc, BadRequest) else f"{type(exc).__name__}: {exc}"
                emulator.refuse("control", why)
                reply = {"ok": False, "error": why}
            self.wfile.write((json.dumps(reply) + "\n").encode())
            if reply.get("shutdown") or too_long:
                break


def _finite(value, what: str, low: float = -math.inf, high: float = math.inf) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not low <= value <= high:  # NaN fails
        raise BadRequest(f"{what} must be a number in [{low:g}, {high:g}], got {value!r}"[:200])
    return float(value)


def _vector6(value, what: str, bound: float) -> list:
    if not isinstance(value, list) or len(value) != 6:
        raise BadRequest(f"{what} must be a list of 6 numbers, got {value!r}"[:200])
    return [_finite(v, what, -bound, bound) for v in value]


def _sensor_id(value) -> int:
    if isinstance(value, bool) or value not in SENSOR_IDS:
        raise BadRequest(f"sensor must be one of {list(SENSOR_IDS)}, got {value!r}"[:200])
    return int(value)


def _target(value):
    """None, or (IP address, port) checked for its form; whether it is loopback, Emulator.control."""
    if value is None:
        return None
    if (not isinstance(value, list) or len(value) != 2 or not isinstance(value[0], str)
            or isinstance(value[1], bool) or not isinstance(value[1], int) or not 1 <= value[1] <= 65535
            or _address(value[0]) is None):
        raise BadRequest(f"target must be null or [IP address, port 1-65535], got {value!r}"[:200])
    return (str(_address(value[0])), value[1])  # `localhost` as its address: sendto never looks a name up


# op -> {argument: checker(value) -> checked value}; arguments not listed are refused.
OPS = {
    "state": {}, "protective_stop": {}, "emergency_stop": {}, "clear_stops": {}, "shutdown": {},
    "set_tcp_force": {"wrench": lambda v: _vector6(v, "wrench", 1e6)},
    "set_sensor": {"sensor": lambda v: _sensor_id(v), "wrench": lambda v: _vector6(v, "wrench", 1e6)},
    "sensor_stream": {"target": _target},
    "pause_sensor": {"seconds": lambda v: _finite(v, "seconds", 0.0, 3600.0)},
    "drop_link": {"seconds": lambda v: _finite(v, "seconds", 0.0, 60.0)},
    "set_pose": {"pose": lambda v: _vector6(v, "pose", 100.0)},
    "participant": {name: (lambda v, name=name: _participant_arg(name, v)) for name in PARTICIPANT_ARGS},
}
REQUIRED = {"set_tcp_force": ("wrench",), "set_sensor": ("sensor", "wrench"), "sensor_stream": ("target",),
            "pause_sensor": ("seconds",), "set_pose": ("pose",)}  # a participant's `commitment`: checked by the twin


def _participant_arg(name: str, value):
    try:
        return participant_arg(name, value)
    except ValueError as exc:
        raise BadRequest(str(exc)) from None


def parse_request(line: bytes) -> dict:
    """One control request (a JSON object with `op`), every argument checked; BadRequest otherwise."""
    try:
        request = json.loads(line)
    except (ValueError, RecursionError) as exc:  # UnicodeDecodeError and JSONDecodeError are ValueErrors
        raise BadRequest(f"not a JSON object ({type(exc).__name__})") from None
    if not isinstance(request, dict) or not isinstance(request.get("op"), str):
        raise BadRequest("a request is a JSON object with an `op`")
    op = request["op"]
    if op not in OPS:
        raise BadRequest(f"unknown op {op!r} (expected one of: {', '.join(OPS)})"[:300])
    args = {k: v for k, v in request.items() if k != "op"}
    unknown = sorted(set(args) - set(OPS[op]))
    if unknown:
        raise BadRequest(f"{op}: unknown argument {unknown[0]!r}"[:200])
    missing = [k for k in REQUIRED.get(op, ()) if k not in args]
    if missing:
        raise BadRequest(f"{op}: missing {missing[0]!r}")
    return {"op": op, **{k: OPS[op][k](v) for k, v in args.items()}}


MAX_LOGGED = 100  # refusals printed; the rest are counted in `state`


class Emulator:
    """The servers and the controller's periodic loop, in the calling process."""

    def __init__(self, options: EmulatorOptions):
        check_options(options)
        self.options = options
        self.lock = threading.RLock()
        self.controller = SimController(
            period=1.0 / options.frequency,
            start_pose=tuple(options.start_pose),
            stop_deceleration=options.stop_deceleration,
            version=tuple(options.version),
        )
        self.sessions: set[_RtdeSession] = set()
        self.sockets: set[socket.socket] = set()
        self.dropped_until = 0.0
        self.sensor_wrenches = {i: np.zeros(6) for i in SENSOR_IDS}
        target = options.sensor_target
        self.sensor_target = (str(_address(target[0])), target[1]) if target else None
        self.sensor_key = read_key_file(options.sensor_key_file) if options.sensor_key_file else None
        self.refused: dict[str, int] = {}  # port name -> requests refused
        self._bias_stamps: dict[int, int] = {}  # sensor -> the last signed bias request's stamp
        self._logged = 0
        self.sensor_paused_until = 0.0
        self._stop = threading.Event()
        self._servers: list[_Server] = []
        self.overruns = 0
        self.twin = make_twin(options.twin, options.sensor_rate) if options.twin is not None else None

    # ---- bookkeeping used by the handlers ----
    def refuse(self, port: str, why: str) -> None:
        """A refused request: counted, and one line on stderr (the first MAX_LOGGED of them)."""
        with self.lock:
            self.refused[port] = self.refused.get(port, 0) + 1
            self._logged += 1
            logged = self._logged
        if logged <= MAX_LOGGED:
            more = "; further refusals are counted in `state`, not printed" if logged == MAX_LOGGED else ""
            print(f"ur-emulator: refused a {port} request: {why}{more}", file=sys.stderr, flush=True)

    def note(self, text: str) -> None:
        if not self.options.quiet:
            print(f"[ur-emulator t={self.controller.t:.3f}] {text}", flush=True)

    def accepting(self) -> bool:
        return time.monotonic() >= self.dropped_until

    def register(self, sock):
        with self.lock:
            self.sockets.add(sock)

    def unregister(self, sock):
        with self.lock:
            self.sockets.discard(sock)

    def add_session(self, session):
        with self.lock:
            self.sessions.add(session)

    def remove_session(self, session):
        with self.lock:
            self.sessions.discard(session)

    def write_inputs(self, values: dict) -> None:
        with self.lock:
            self.controller.write_inputs(values)

    def run_script(self, text: str) -> None:
        refused = {"local_mode", "refuse_script"} & set(self.options.faults)
        if refused:
            self.controller._event(f"script ignored ({min(refused)})")
            return
        with self.lock:
            self.controller.start_program(text)
        self.note("script received: " + text.split("\n", 1)[0])

    def dashboard(self, command: str) -> str:
        c = self.controller
        major, minor, bugfix, build = self.options.version
        with self.lock:
            lower = command.lower()
            if lower == "polyscopeversion" or lower == "version":
                return f"URSoftware {major}.{minor}.{bugfix}.{build} (Jan 01 2024)"
            if lower == "get serial number":
                return self.options.serial_number
            if lower == "get robot model":
                return self.options.robot_model
            if lower == "is in remote control":
                return "false" if "local_mode" in self.options.faults else "true"
            if lower == "running":
                return f"Program running: {'true' if c.program_running else 'false'}"
            if lower == "robotmode":
                return "Robotmode: RUNNING"
            if lower in ("safetystatus", "safetymode"):
                state = "ROBOT_EMERGENCY_STOP" if c.emergency_stop else (
                    "PROTECTIVE_STOP" if c.protective_stop else "NORMAL")
                return f"{'Safetystatus' if lower == 'safetystatus' else 'Safetymode'}: {state}"
            if lower == "programstate":
                return ("PLAYING" if c.program_running else "STOPPED") + " rtde_control"
            if lower == "stop":
                c.stop_program("dashboard stop")
                return "Stopped"
            if lower == "unlock protective stop":
                c.protective_stop = False
                return "Protective stop releasing"
            if lower == "quit":
                return "Disconnected"
            if lower == "get loaded program":
                return "Loaded program: <unnamed>"
            if lower.startswith(("close safety popup", "close popup", "popup", "addtolog")):
                return "ok"
            if lower in ("power on", "power off", "brake release", "play", "pause", "restart safety"):
                return {"power on": "Powering on", "power off": "Powering off", "brake release": "Brake releasing",
                        "play": "Starting program", "pause": "Pausing program",
                        "restart safety": "Restarting safety"}[lower]
            if lower == "is program saved":
                return "true rtde_control"
        return f"could not understand: '{command}'"

    # ---- the control port ----
    def control(self, request: dict) -> dict | None:
        op = request.get("op")
        c = self.controller
        with self.lock:
            if op == "state":
                return {
                    "t": c.t, "pose": list(c.pose), "speed": list(c.speed),
                    "program_running": c.program_running, "protective_stop": c.protective_stop,
                    "emergency_stop": c.emergency_stop, "watchdog": c.watchdog,
                    "sessions": len(self.sessions), "commands": {str(k): v for k, v in c.commands_seen.items()},
                    "log": c.log[-50:], "overruns": self.overruns,
                    "link_dropped": not self.accepting(), "refused": dict(self.refused),
                    "sensor_target": list(self.sensor_target) if self.sensor_target else None,
                    "twin": self.twin.state() if self.twin is not None else None,
                }
            if op == "set_tcp_force":
                c.external_wrench = np.array(request["wrench"], dtype=float)
            elif op == "set_sensor":
                self.sensor_wrenches[request["sensor"]] = np.array(request["wrench"], dtype=float)
            elif op == "sensor_stream":
                target = request["target"]
                if target is not None and not self.options.allow_remote and not _loopback(target[0]):
                    raise BadRequest(f"sensor_stream: {target[0]} is not a loopback address (the emulator was "
                                     "not started with --allow-remote)")
                self.sensor_target = target
            elif op == "pause_sensor":
                self.sensor_paused_until = time.monotonic() + request["seconds"]
            elif op == "protective_stop":
                c.trigger_protective_stop()
            elif op == "emergency_stop":
                c.trigger_emergency_stop()
            elif op == "clear_stops":
                c.clear_stops()
            elif op == "drop_link":
                self.drop_link(request.get("seconds", 1.0))
            elif op == "set_pose":
                c.pose = np.array(request["pose"], dtype=float)
                c.speed = np.zeros(6)
            elif op == "participant":
                if self.twin is None:
                    raise BadRequest("participant: this emulator has no twin (start it with --partner human)")
                try:
                    return {"participant": self.twin.assign(**{k: v for k, v in request.items() if k != "op"})}
                except ValueError as exc:
                    raise BadRequest(f"participant: {exc}"[:300]) from None
            elif op == "shutdown":
                self._stop.set()
                return {"shutdown": True}
            else:
                raise BadRequest(f"unknown op {op!r}")
        return None

    def _bias_requests(self, udp: socket.socket, most: int = 8) -> None:
        """The fake Pi's side of a bias request (sensor_packet.py): one the adapter may send (signed
        with a rising stamp when there is a key) is logged; anything else is refused. The emulated
        sensors read the true forces either way: the adapter subtracts its own bias."""
        for _ in range(most):
            try:
                data, sender = udp.recvfrom(256)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                continue
            request = parse_bias_request(data, self.sensor_key)
            if isinstance(request, str):
                self.refuse("sensor", f"a datagram from {sender[0]}:{sender[1]} that is no bias request ({request})")
                continue
            sensor, stamp = request
            if self.sensor_key and stamp <= self._bias_stamps.get(sensor, -1):
                self.refuse("sensor", f"a replayed bias request for sensor {sensor}")
                continue
            self._bias_stamps[sensor] = stamp
            with self.lock:
                self.controller._event(f"bias requested for sensor {sensor}")

    def drop_link(self, seconds: float) -> None:
        """Close every client connection and refuse new ones for `seconds` (a pulled cable)."""
        with self.lock:
            self.dropped_until = time.monotonic() + seconds
            for sock in list(self.sockets):
                try:
                    sock.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass
            self.controller._event(f"link dropped for {seconds:g} s")

    # ---- running ----
    def start_servers(self) -> None:
        check_options(self.options)
        host = self.options.host
        table = [(RTDE_PORT, _RtdeHandler), (DASHBOARD_PORT, _DashboardHandler), (SCRIPT_PORT, _ScriptHandler),
                 (CONTROL_PORT, _ControlHandler)]
        names = {RTDE_PORT: "rtde", DASHBOARD_PORT: "dashboard", SCRIPT_PORT: "script", CONTROL_PORT: "control"}
        self._udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self._udp.bind((host, self.options.sensor_source_port))  # the source a receiver checks
        except OSError:
            self._udp.close()
            raise
        for port, handler in table:
            server = _Server((host, self.options.port(port)), handler, self, names[port])
            self._servers.append(server)
            threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True,
                             name=f"ur-emulator-{port}").start()

    def serve(self) -> None:
        """Run until a `shutdown` request (or KeyboardInterrupt): the controller's periodic loop.
        Starts the servers unless `start_servers()` already did."""
        if not self._servers:
            self.start_servers()
        # A real controller runs on its own real-time hardware; this one shares the machine with its
        # client. A collector pause of its own heap would stall every thread, its RTDE reader among
        # them, and read as the client's silence: the watchdog would fire on a client that kept time.
        gc.disable()
        gc.freeze()
        self.note(f"serving on {self.options.host} (port base {self.options.port_base})")
        udp = self._udp
        udp.setblocking(False)  # bias requests are read between readings, never waited for
        period = self.controller.period
        sensor_every = max(1, round(self.options.frequency / self.options.sensor_rate))
        seq, tick = 0, 0
        parent = self.options.parent_pid
        deadline = time.perf_counter()
        try:
            while not self._stop.is_set():
                deadline += period
                with self.lock:
                    self.controller.tick()
                    # The twin's tray, once a participant holds it, makes the wrenches and the readings' rate.
                    fresh = self.twin.step(self.controller, self.sensor_wrenches) if self.twin is not None else None
                    sessions = [s for s in self.sessions if s.started and s.output_struct is not None]
                    packages = []
                    for session in sessions:
                        if tick % session.output_every == 0:
                            try:
                                packages.append((session, session.package(self.controller)))
                            except (struct.error, TypeError, ValueError, OverflowError) as exc:
                                session.started = False  # a recipe that cannot be packed ends its connection
                                self.refuse("rtde", f"an output recipe that cannot be sent ({exc})")
                                _shut(session.sock)
                    readings = []
                    due = tick % sensor_every == 0 if fresh is None else fresh
                    if self.sensor_target and due and time.monotonic() >= self.sensor_paused_until:
                        readings = [pack_reading(i, seq, self.controller.t, w, self.sensor_key)
                                    for i, w in self.sensor_wrenches.items()]
                        seq += 1
                for session, data in packages:
                    try:
                        session.send(data)
                    except OSError:
                        self.remove_session(session)
                for data in readings:
                    try:
                        udp.sendto(data, self.sensor_target)
                    except OSError:
                        pass
                if readings:
                    self._bias_requests(udp)
                tick += 1
                if parent is not None and tick % 250 == 0 and not _alive(parent):
                    break
                delay = deadline - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
                elif delay < -10 * period:
                    self.overruns += 1
                    deadline = time.perf_counter()
        except KeyboardInterrupt:
            pass
        finally:
            udp.close()
            for server in self._servers:
                server.shutdown()
                server.server_close()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return os.getppid() == pid


def serve(options: EmulatorOptions) -> None:
    Emulator(options).serve()


def _address(host: str):
    """An IPv4 address or `localhost`, never a name lookup (that would send a DNS query); else None."""
    if host == "localhost":
        return ipaddress.IPv4Address("127.0.0.1")
    if not isinstance(host, str):
        return None
    try:
        return ipaddress.IPv4Address(host)
    except ValueError:
        return None


def _loopback(host: str) -> bool:
    address = _address(host)
    return address is not None and address.is_loopback


def check_options(options: EmulatorOptions) -> None:
    """ValueError, one line, unless the options can be served: ports in range, known faults, a
    loopback host and sensor target unless `allow_remote`."""
    if _address(options.host) is None:
        raise ValueError(f"--host {options.host!r} is not an IPv4 address (e.g. 127.0.0.2)")
    if not options.allow_remote and not _loopback(options.host):
        raise ValueError(f"--host {options.host} is not a loopback address: the emulator would serve its script "
                         "and control ports to the network; add --allow-remote if that is meant")
    for port in (RTDE_PORT, DASHBOARD_PORT, SCRIPT_PORT, CONTROL_PORT):
        if not 1 <= options.port(port) <= 65535:
            raise ValueError(f"--port-base {options.port_base} puts port {port} at {options.port(port)}, "
                             "outside 1-65535")
    unknown = sorted(set(options.faults) - set(FAULTS))
    if unknown:
        raise ValueError(f"unknown fault {unknown[0]!r} (expected one of: {', '.join(FAULTS)})")
    if options.sensor_target is not None:
        if not isinstance(options.sensor_target, (list, tuple)) or len(options.sensor_target) != 2:
            raise ValueError(f"--sensor-target {options.sensor_target!r} is not HOST:PORT")
        host, port = options.sensor_target
        if isinstance(port, bool) or not (isinstance(port, int) and 1 <= port <= 65535):
            raise ValueError(f"--sensor-target port {port!r} is outside 1-65535")
        if _address(str(host)) is None:
            raise ValueError(f"--sensor-target {host!r} is not an IPv4 address (e.g. 127.0.0.1)")
        if not options.allow_remote and not _loopback(str(host)):
            raise ValueError(f"--sensor-target {host}:{port} is not a loopback address: the emulator would send "
                             "its sensor stream to the network; add --allow-remote if that is meant")
    port = options.sensor_source_port
    if isinstance(port, bool) or not isinstance(port, int) or not 1 <= port <= 65535:
        raise ValueError(f"--sensor-source-port {port!r} is outside 1-65535")
    if options.sensor_key_file is not None:
        try:
            read_key_file(options.sensor_key_file)
        except ValueError as exc:
            raise ValueError(f"--sensor-key-file: {exc}") from None
    for name in ("frequency", "sensor_rate", "stop_deceleration"):
        value = getattr(options, name)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
            raise ValueError(f"{name} {value!r} must be a positive number")
    if options.twin is not None:
        make_twin(options.twin, options.sensor_rate)  # ValueError naming what is wrong


def parse_version(text: str) -> tuple:
    """`5.11.1.108318` -> (5, 11, 1, 108318); 1 to 4 parts, missing ones 0; ValueError otherwise."""
    parts = str(text).strip().split(".")
    if not 1 <= len(parts) <= 4 or not all(p.isdigit() and int(p) < 2 ** 32 for p in parts):
        raise ValueError(f"--version {text!r} is not a controller version like 5.11.1.108318")
    return tuple(([int(p) for p in parts] + [0, 0, 0])[:4])


def parse_sensor_target(text: str) -> tuple:
    """`HOST:PORT` -> (host, port); ValueError otherwise."""
    host, sep, port = str(text).rpartition(":")
    if not sep or not host or not port.isdigit():
        raise ValueError(f"--sensor-target {text!r} is not HOST:PORT")
    return host, int(port)


def ports_free(host: str = "127.0.0.1", port_base: int = 0, sensor_source_port: int = 5006,
               within: float = 0.0) -> str | None:
    """None if the emulator's ports (and its sensor stream's UDP source port) can be bound on
    `host`, else why not (for test skips). `within`: seconds to keep asking while they are taken
    (an emulator that has just stopped may still be closing its sockets)."""
    deadline = time.monotonic() + within
    while True:
        problem = _ports_taken(host, port_base, sensor_source_port)
        if problem is None or time.monotonic() >= deadline:
            return problem
        time.sleep(0.1)


def _ports_taken(host: str, port_base: int, sensor_source_port: int) -> str | None:
    ports = [(port_base + p, socket.SOCK_STREAM) for p in (RTDE_PORT, DASHBOARD_PORT, SCRIPT_PORT, CONTROL_PORT)]
    for port, kind in [*ports, (sensor_source_port, socket.SOCK_DGRAM)]:
        s = socket.socket(socket.AF_INET, kind)
        if kind == socket.SOCK_STREAM:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind((host, port))
        except OSError as exc:
            what = "UDP port" if kind == socket.SOCK_DGRAM else "port"
            return f"cannot bind {what} {port} on {host} ({exc.strerror})"
        finally:
            s.close()
    return None


class EmulatorControl:
    """A client of the emulator's control port (JSON lines), with timeouts."""

    def __init__(self, host: str = "127.0.0.1", port: int = CONTROL_PORT, timeout: float = 2.0):
        self.sock = socket.create_connection((host, port), timeout=timeout)
        self.file = self.sock.makefile("rwb", buffering=0)

    def request(self, op: str, **args) -> dict:
        self.file.write((json.dumps({"op": op, **args}) + "\n").encode())
        line = self.file.readline()
        if not line:
            raise ConnectionError("emulator control port closed")
        reply = json.loads(line)
        if not reply.get("ok"):
            raise RuntimeError(f"emulator: {reply.get('error')}")
        return reply

    def state(self) -> dict:
        return self.request("state")

    def close(self) -> None:
        try:
            self.sock.close()
        except OSError:
            pass


class EmulatorProcess:
    """The emulator in a child process (`python -m proactive_hri.plant.ur.emulator`): it shares no GIL with ur_rtde."""

    def __init__(self, options: EmulatorOptions | None = None, ready_timeout: float = 10.0, stderr=None):
        self.options = options or EmulatorOptions()
        self.ready_timeout = ready_timeout
        self.stderr = stderr  # where the child's one-line complaints go (default: this process's stderr)
        self.process: subprocess.Popen | None = None
        self.control: EmulatorControl | None = None

    def start(self) -> "EmulatorProcess":
        options = asdict(self.options)
        options["parent_pid"] = os.getpid()
        args = [sys.executable, "-m", "proactive_hri.plant.ur.emulator", "--options-json", json.dumps(options)]
        self.process = subprocess.Popen(args, stdin=subprocess.DEVNULL, stderr=self.stderr)
        deadline = time.monotonic() + self.ready_timeout
        while True:
            try:
                self.control = EmulatorControl(self.options.host, self.options.port(CONTROL_PORT))
                return self
            except OSError:
                if time.monotonic() > deadline or self.process.poll() is not None:
                    self.stop()
                    raise RuntimeError("the UR emulator did not start") from None
                time.sleep(0.02)

    def stop(self, timeout: float = 3.0) -> None:
        if self.control is not None:
            try:
                self.control.request("shutdown")
            except (OSError, RuntimeError, ValueError):
                pass
            self.control.close()
            self.control = None
        if self.process is not None:
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout)
            self.process = None

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()


def add_arguments(parser) -> None:
    """The command's flags (shared with `proactive ur-emulator`); values are checked by
    `options_from_args`, so a bad one is one line, not argparse's usage."""
    parser.add_argument("--host", default="127.0.0.1", help="address to serve on (loopback: any 127.x.y.z)")
    parser.add_argument("--allow-remote", action="store_true",
                        help="let --host / --sensor-target be a non-loopback address (serves the network)")
    parser.add_argument("--port-base", default="0", metavar="N",
                        help="added to every port (RTDE 30004, dashboard 29999, script 30003, control 30100); "
                             "ur_rtde itself only uses the standard ports")
    parser.add_argument("--version", default=None, help="controller version to report (default 5.11.1.108318)")
    parser.add_argument("--sensor-target", default=None, metavar="HOST:PORT",
                        help="stream the tray's two sensor readings there over UDP (e.g. 127.0.0.1:5005)")
    parser.add_argument("--sensor-source-port", default="5006", metavar="N",
                        help="send the stream from this UDP port of --host (a receiver accepts readings only from its "
                             "configured source; default 5006)")
    parser.add_argument("--sensor-key-file", default=None, metavar="FILE",
                        help="sign every reading with the hex key in FILE (HMAC-SHA256), as sensor_stream.key_file")
    parser.add_argument("--fault", action="append", default=[], metavar="NAME",
                        help="fail like a real controller: " + "; ".join(f"{k}: {v}" for k, v in FAULTS.items()))
    parser.add_argument("--verbose", action="store_true", help="print what the clients do")


def options_from_args(args) -> EmulatorOptions:
    """The checked options; ValueError (one line) on a bad value."""
    try:
        port_base = int(args.port_base)
    except ValueError:
        raise ValueError(f"--port-base {args.port_base!r} is not an integer") from None
    try:
        source_port = int(args.sensor_source_port)
    except ValueError:
        raise ValueError(f"--sensor-source-port {args.sensor_source_port!r} is not an integer") from None
    options = EmulatorOptions(host=args.host, port_base=port_base, quiet=not args.verbose,
                              allow_remote=args.allow_remote, faults=tuple(args.fault),
                              sensor_source_port=source_port, sensor_key_file=args.sensor_key_file)
    if args.version:
        options.version = parse_version(args.version)
    if args.sensor_target:
        options.sensor_target = parse_sensor_target(args.sensor_target)
    check_options(options)
    return options


def main(argv: list[str] | None = None) -> int:
    """`python -m proactive_hri.plant.ur.emulator` / `proactive ur-emulator`: serve until Ctrl-C or `shutdown`."""
    import argparse  # only when run as a program

    parser = argparse.ArgumentParser(prog="ur-emulator", description=__doc__.split("\n\n")[0])
    add_arguments(parser)
    parser.add_argument("--options-json", default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    try:
        if args.options_json:
            try:
                options = EmulatorOptions(**json.loads(args.options_json))
            except TypeError as exc:
                raise ValueError(f"--options-json: {exc}") from None
            check_options(options)
        else:
            options = options_from_args(args)
    except ValueError as exc:
        print(f"ur-emulator: {exc}", file=sys.stderr)
        return 2
    return serve_checked(options, announce=not args.options_json)


def serve_checked(options: EmulatorOptions, announce: bool = True) -> int:
    """Serve checked options; 2 with one line if the ports cannot be bound."""
    problem = ports_free(options.host, options.port_base, options.sensor_source_port)
    if problem:
        print(f"ur-emulator: {problem}", file=sys.stderr)
        return 2
    if announce:
        faults = f"; faults: {', '.join(options.faults)}" if options.faults else ""
        if options.twin is not None:
            faults += "; a simulated participant holds the tray (set one per trial: the `participant` request)"
        print(f"ur-emulator: serving a UR {options.robot_model} (controller {'.'.join(map(str, options.version))}) "
              f"on {options.host}; control port {options.port(CONTROL_PORT)}{faults}; Ctrl-C to stop", flush=True)
    try:
        serve(options)
    except OSError as exc:  # a port taken between the check and the bind
        print(f"ur-emulator: cannot serve on {options.host} ({exc.strerror or exc})", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["EmulatorOptions", "Emulator", "EmulatorProcess", "EmulatorControl", "serve", "ports_free", "FAULTS",
           "check_options", "add_arguments", "options_from_args",
           "RTDE_PORT", "DASHBOARD_PORT", "SCRIPT_PORT", "CONTROL_PORT"]
