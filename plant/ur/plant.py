"""`UrPlant`: the `Plant` protocol over a UR e-Series arm through ur_rtde.

Every 2 ms the loop calls `read()` (pose, twist and wrenches in the task frame), `command(twist)`
(the grip twist -> `speedL`, which also kicks the watchdog) and `step(dt)` (`waitPeriod`). Each `read()`
checks, in order: both RTDE links connected, the robot's time stamp advancing, no protective or
emergency stop, the control script running, the sensor stream fresh, the robot-side force and the
workspace within limits. Any failure — and any exception, Ctrl-C or exit — stops the arm
(`speedStop`, then `stopScript`) and raises `UrFault`; a failing ur_rtde constructor or call is a
`UrFault` too. On a dead link nothing can be sent: the UR watchdog, armed at `reset()` and kicked
every cycle, stops the arm by itself within 1 / min_frequency.

ur_rtde (1.6.x, no flag turns this off) reconnects by itself: its control interface's receive
thread on a read error, and every command on a write error, which then also reconnects from the
caller's thread. Two threads reconnecting the same client race over its sockets and robot state
(a segfault). So once either link is seen down the adapter never calls the control interface
again: the stop goes to the dashboard over a plain socket, and the watchdog does the rest.

ur_rtde is imported when a `UrPlant` is made, never before: the rest of the package installs and
runs without it.
"""

from __future__ import annotations

import atexit
import gc
import math
import os
import select
import socket
import time
from array import array

from proactive_hri.config.errors import RobotStopped

from ..protocol import Pose, Sample, Twist, Wrench, ZERO_WRENCH
from . import native_output
from .beeps import Beeper
from .config import HardwareConfig, HardwareError, parse_version
from .forces import SensorTimeout, UdpSensors
from .frames import TaskFrame

DASHBOARD_PORT, SCRIPT_PORT, RTDE_PORT = 29999, 30003, 30004
RECEIVE_VARIABLES = ["timestamp", "actual_TCP_pose", "actual_TCP_speed", "actual_TCP_force",
                     "robot_status_bits", "safety_status_bits", "safety_mode", "runtime_state", "robot_mode"]


class UrFault(RuntimeError, RobotStopped):
    """The adapter stopped the arm. `kind`: connect (a ur_rtde client could not be made), link,
    stale_timestamp, protective_stop, emergency_stop, script_stopped, stale_sensor, force,
    workspace, command, exception, stopped. `str()` is one line."""

    def __init__(self, kind: str, message: str):
        self.kind = kind
        self.robot_time: float | None = None  # the robot's time stamp of the cycle that found it
        self.message = " ".join(str(message).split())  # ur_rtde's messages may span lines
        self.stop = ""  # what the adapter did to stop the arm
        super().__init__(f"UR stopped ({kind}): {self.message}")

    def add_stop(self, what: str) -> None:
        self.stop = what
        self.args = (f"UR stopped ({self.kind}): {self.message}; {what}",)


# What ur_rtde's own messages mean for the person at the pendant.
_HINTS = (
    ("remote control", "switch the pendant to remote control"),
    ("Failed to start control script", "is the pendant in remote control, with no other program running?"),
    ("already in use", "another client (EtherNet/IP, PROFINET, an RTDE program) holds the input registers"),
    ("Could not connect", "is the controller on and reachable?"),
)


def _ur_rtde_error(host: str, what: str, exc: BaseException) -> UrFault:
    text = str(exc) or type(exc).__name__
    hint = next((h for key, h in _HINTS if key.lower() in text.lower()), None)
    log = native_output.log_path()
    return UrFault("connect", f"ur_rtde's {what} on {host} failed: {text}" + (f" ({hint})" if hint else "")
                   + (f"; ur_rtde's messages: {log}" if log else ""))


def _connect(host: str, what: str, make):
    """`make()`, a ur_rtde constructor or connect; its failure (RuntimeError, and whatever else
    the binding raises) a UrFault."""
    try:
        return make()
    except Exception as exc:  # noqa: BLE001 - every failure of the robot's client is a fault, never a traceback
        raise _ur_rtde_error(host, what, exc) from None


def import_ur_rtde():
    """(rtde_control, rtde_receive, dashboard_client), or a HardwareError saying how to install."""
    try:
        import dashboard_client  # ur_rtde (an optional binary wheel) only when a robot connects
        import rtde_control
        import rtde_receive
    except ImportError as exc:
        raise HardwareError(f"ur_rtde is not importable ({exc}); install it with pip install 'proactive-hri[hardware]'"
                            ) from None
    return rtde_control, rtde_receive, dashboard_client


def probe(config: HardwareConfig) -> None:
    """Each of the UR's ports answers a TCP connect within robot.connect_timeout."""
    host, timeout = config.robot.host, config.robot.connect_timeout
    for port in (DASHBOARD_PORT, SCRIPT_PORT, RTDE_PORT):
        try:
            socket.create_connection((host, port), timeout=timeout).close()
        except OSError as exc:
            why = "timed out" if isinstance(exc, TimeoutError) else (exc.strerror or str(exc))
            raise config.error("robot.host", f"{host} is unreachable (port {port}: {why} within {timeout:g} s)"
                               ) from None


def preflight(config: HardwareConfig, dashboard_client):
    """Reach the robot, check what it is and that it is ready; nothing moves.

    Returns (what it found, the connected dashboard client): the plant keeps the dashboard to stop
    the program where RTDE cannot (ur_rtde refuses every command during a protective stop)."""
    probe(config)
    host = config.robot.host
    dash = _connect(host, "dashboard client", lambda: dashboard_client.DashboardClient(host))
    try:
        try:
            dash.connect(int(config.robot.connect_timeout * 1000))
            text = dash.polyscopeVersion()
            model = dash.getRobotModel().strip()
            safety = dash.safetystatus().strip()
        except Exception as exc:  # noqa: BLE001
            raise _ur_rtde_error(host, "dashboard client", exc) from None
        version = _version_in(text)
        want = config.robot.controller
        if version is None or version[0] > want.max_major or version < want.min_version:
            found = ".".join(map(str, version)) if version else repr(text)
            need = ".".join(map(str, want.min_version))
            raise config.error("robot.controller.min_version",
                               f"the controller runs PolyScope {found}; this config needs {need} to "
                               f"{want.max_major}.x (e-Series, RTDE at {config.robot.frequency:g} Hz)")
        if model != config.robot.model:
            raise config.error("robot.model",
                               f"the robot reports model {model!r}, the config says {config.robot.model!r}")
        if "NORMAL" not in safety.upper():
            raise config.error("robot.host", f"the robot is not ready ({safety}); clear it on the teach pendant")
    except BaseException:
        try:
            dash.disconnect()
        except Exception:  # noqa: BLE001
            pass
        raise
    return {"version": version, "model": model, "safety": safety}, dash


def _version_in(text: str) -> tuple[int, ...] | None:
    for word in text.replace("(", " ").split():
        if word[:1].isdigit() and "." in word:
            try:
                return parse_version(word)
            except ValueError:
                return None
    return None


class RtdeSockets:
    """The RTDE connections ur_rtde opened, watched by the adapter itself with poll(0): a connection
    the controller reset or closed is seen before the next write, not after ur_rtde's write failed
    (which makes it drop and reconnect its socket from the caller's thread while its own receive
    thread still polls it: the segfault). Reads nothing. Linux (/proc); elsewhere it sees nothing."""

    DEAD = select.POLLHUP | select.POLLERR | select.POLLNVAL | getattr(select, "POLLRDHUP", 0)

    def __init__(self, host: str, port: int, before: set[int]):
        self.poller = select.poll()
        self.fds = []
        try:
            address = socket.gethostbyname(host)
            fds = _socket_fds() - before
        except OSError:
            return
        for fd in sorted(fds):
            try:
                probe = socket.socket(fileno=os.dup(fd))
            except OSError:
                continue
            try:
                if probe.type == socket.SOCK_STREAM and probe.getpeername()[:2] == (address, port):
                    self.fds.append(fd)
                    self.poller.register(fd, self.DEAD)
            except OSError:
                pass
            finally:
                probe.close()

    def dead(self) -> bool:
        return any(events & self.DEAD for _, events in self.poller.poll(0))


def _socket_fds() -> set[int]:
    fds = set()
    for name in os.listdir("/proc/self/fd"):
        try:
            if os.readlink(f"/proc/self/fd/{name}").startswith("socket:"):
                fds.add(int(name))
        except OSError:
            pass
    return fds


class DashboardLine:
    """A plain socket to the dashboard server, for `stop` only: no ur_rtde thread, no reconnect,
    nothing that can crash with the RTDE client. Reopened once if the connection has died."""

    def __init__(self, host: str, timeout: float):
        self.host, self.timeout = host, timeout
        self.sock: socket.socket | None = None
        self._open(timeout)

    def _open(self, timeout: float) -> None:
        self.sock = socket.create_connection((self.host, DASHBOARD_PORT), timeout=timeout)
        self.sock.settimeout(timeout)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)

    def stop(self, timeout: float | None = None) -> str:
        """Send `stop` (the program ends, the arm stops); say how it went. Never raises."""
        for attempt in (0, 1):
            try:
                if self.sock is None:
                    self._open(timeout or self.timeout)
                self.sock.sendall(b"stop\n")  # the dashboard's command; its reply is not awaited
                return "dashboard stop sent"
            except OSError as exc:
                self.close()
                if attempt:
                    return f"dashboard stop failed ({exc.strerror or exc})"
        return "dashboard stop failed"

    def close(self) -> None:
        if self.sock is not None:
            try:
                self.sock.close()
            except OSError:
                pass
            self.sock = None


class CycleStats:
    """Loop period and Python work per cycle, kept for the last `capacity` cycles."""

    def __init__(self, capacity: int = 60 * 500):
        self.capacity = capacity
        self.periods = array("d")
        self.works = array("d")
        self.missed = 0
        self.cycles = 0

    def add(self, period: float, work: float, missed: bool) -> None:
        if len(self.periods) >= self.capacity:
            del self.periods[: self.capacity // 2]
            del self.works[: self.capacity // 2]
        self.periods.append(period)
        self.works.append(work)
        self.cycles += 1
        self.missed += missed


class UrPlant:
    """A UR arm holding the tray's grip end, as a `Plant`. Use as a context manager, or `close()`."""

    def __init__(self, config: HardwareConfig, goals=None, beeper: Beeper | None = None):
        self.config = config
        self.goals = goals
        self.period = config.period
        self.stats = CycleStats()
        self.beeper = beeper or Beeper(config.beeps.enabled, config.beeps.frequency, config.beeps.duration)
        self.frame = TaskFrame(config.task_frame.x_axis_yaw, config.tray.grip_offset)
        self._rc = self._rr = self._dash = None
        self._sensors: UdpSensors | None = None
        self._stopped = False
        self._rtde_sockets: RtdeSockets | None = None
        self._link_down = False  # latched: from here on nothing is sent through ur_rtde's control interface
        self.stop_record: tuple[float, str] | None = None  # (time.monotonic(), what the stop did)
        self._closed = False
        self._gc_restore: bool | None = None  # whether to re-enable garbage collection on close
        self._t_start = None
        self._last_step = None
        self._step_return = None
        self._fault: UrFault | None = None
        self._last_sample: Sample | None = None
        rtde_control, rtde_receive, dashboard_client = import_ur_rtde()
        self.robot_info, dash = preflight(config, dashboard_client)
        try:
            dash.disconnect()  # the stop path keeps its own plain socket to the dashboard (below)
        except Exception:  # noqa: BLE001
            pass
        atexit.register(self.close)
        try:
            try:
                self._dash = DashboardLine(config.robot.host, config.robot.connect_timeout)
            except OSError as exc:
                raise UrFault("connect", f"the dashboard server of {config.robot.host} does not answer "
                                         f"({exc.strerror or exc})") from None
            udp = [spec.sensor for spec in config.forces.values() if spec.source == "udp"]
            if udp:
                stream = config.sensor_stream
                try:
                    self._sensors = UdpSensors(stream.bind, stream.port, {n: stream.sensors[n].id for n in udp},
                                               stream.source, stream.key, stream.max_force, stream.max_torque)
                except OSError as exc:
                    raise config.error("sensor_stream.port", f"cannot listen on {stream.bind}:{stream.port} "
                                                             f"({exc.strerror})") from None
            host, frequency = config.robot.host, config.robot.frequency
            try:
                before = _socket_fds()
            except OSError:
                before = set()
            self._rr = _connect(host, "receive interface",
                                lambda: rtde_receive.RTDEReceiveInterface(host, frequency, RECEIVE_VARIABLES))
            self._rc = _connect(host, "control interface", lambda: rtde_control.RTDEControlInterface(host, frequency))
            self._rtde_sockets = RtdeSockets(host, RTDE_PORT, before)
        except BaseException:
            self.close()
            raise
        self._reset_checks()

    # ---- the Plant protocol ----
    def reset(self, start: Pose) -> Sample:
        # From here until close() the arm is driven at 500 Hz under a 20 ms watchdog: a garbage
        # collection of a large heap pauses Python for longer, so none runs meanwhile.
        if self._gc_restore is None:
            self._gc_restore = gc.isenabled()
            gc.disable()
        return self._guard(self._reset, start)

    def read(self) -> Sample:
        if (self._stopped or self._closed) and self._last_sample is not None:
            return self._last_sample  # after a stop: the last sample, frozen (no new data is trusted)
        sample = self._guard(self._read)
        self._last_sample = sample
        return sample

    @property
    def sensor_rate(self) -> float:
        """Hz of the slowest force source: the runtime designs its filters for it."""
        rates = [self.config.sensor_stream.rate if spec.source == "udp" else self.config.robot.frequency
                 for spec in self.config.forces.values() if spec.source != "none"]
        return min(rates)

    def command(self, twist: Twist) -> None:
        self._guard(self._command, twist)

    def report(self) -> dict:
        """What a trial's summary adds about this plant: the sensor datagrams refused, by reason
        (sender, malformed, unsigned, mac, sensor, sequence), and the cycles that missed their
        period (longer than `checks.overrun_factor` periods) out of all, each only when there were any:
        a trial whose 500 Hz period did not hold is not the controller the chart describes."""
        rejected = dict(self._sensors.rejected) if self._sensors is not None else {}
        report = {"sensor_rejected": rejected} if rejected else {}
        if self.stats.missed:
            report.update(missed_cycles=self.stats.missed, cycles=self.stats.cycles)
        return report

    def step(self, dt: float) -> None:
        self._guard(self._step, dt)

    def close(self) -> None:
        """Stop the arm (if still moving), stop the script, disconnect. Idempotent."""
        if self._closed:
            return
        self._closed = True
        atexit.unregister(self.close)
        self._stop_arm()
        if self._gc_restore:
            gc.enable()
        self._gc_restore = None
        # ur_rtde's destructors disconnect (sleeping 0.5 s each): drop the interfaces here, not at
        # some later, random moment when the sleep would starve another UrPlant's watchdog.
        self._rc = self._rr = None
        if self._dash is not None:
            self._dash.close()
            self._dash = None
        if self._sensors is not None:
            self._sensors.close()
        self.beeper.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ---- internals ----
    def _guard(self, method, *args):
        if self._stopped:
            raise self._fault or UrFault("stopped", "the arm was stopped; make a new UrPlant")
        try:
            return method(*args)
        except UrFault as fault:
            fault.robot_time = self._last_ts
            self._fault = fault
            self._stop_arm()
            raise fault from None
        except RuntimeError as exc:  # ur_rtde raises RuntimeError when the link breaks mid-call
            self._link_down = True  # and has just tried to reconnect from this thread: do not call it again
            self._fault = UrFault("link", f"ur_rtde: {exc}")
            self._fault.robot_time = self._last_ts
            self._stop_arm()
            raise self._fault from None
        except BaseException as exc:  # exceptions, Ctrl-C, SystemExit: stop first, then let it go
            self._fault = UrFault("exception", f"{type(exc).__name__}: {exc}")
            self._stop_arm()
            raise

    def _stop_arm(self) -> None:
        """speedStop then stopScript while both links are up; in a safety stop (RTDE refuses
        commands) or with a link down, the dashboard's `stop` over a plain socket and the watchdog.
        Records what it did in `stop_record` and on the fault. Never raises."""
        if self._stopped:
            return
        self._stopped = True
        if self._rc is None:
            return
        rc, rr, config = self._rc, self._rr, self.config
        done = []
        try:
            if not self._link_down and not (rc.isConnected() and rr.isConnected()):
                self._link_down = True
            if self._rtde_sockets is not None and self._rtde_sockets.dead():
                self._link_down = True
            if not self._link_down:
                if rr.isProtectiveStopped() or rr.isEmergencyStopped():
                    done.append(self._dash.stop())  # the arm is already held; end the program
                elif rc.speedStop(config.limits.stop_deceleration):
                    done.append("speedStop sent")
                    done.append("stopScript sent" if rc.stopScript() else "stopScript refused")
                else:
                    done.append("speedStop refused")
                    done.append(self._dash.stop())
        except Exception:  # noqa: BLE001 - a call that failed here failed on the link
            self._link_down = True
        if self._link_down:
            watchdog = 1.0 / config.watchdog_min_frequency
            done.append("link down, nothing sent over RTDE")
            done.append(self._dash.stop(timeout=watchdog))  # after that long the watchdog has stopped the arm
            done.append(f"the UR watchdog stops the arm {watchdog * 1000:g} ms after the last kick")
            log = native_output.log_path()
            if log:
                done.append(f"ur_rtde's messages: {log}")
        self.stop_record = (time.monotonic(), ", ".join(done))
        if self._fault is not None:
            self._fault.add_stop(self.stop_record[1])

    def _reset_checks(self) -> None:
        self._last_ts = None
        self._stale = 0
        self._grasped = False
        self._at_goal = None

    def _reset(self, start: Pose) -> Sample:
        config, rc, rr = self.config, self._rc, self._rr
        self._reset_checks()
        self._check_link()
        rc.speedL([0.0] * 6, config.limits.acceleration, 0.0)
        rc.kickWatchdog()
        if config.forces["robot"].source == "ur_tcp":
            if not rc.zeroFtSensor():
                raise UrFault("command", "zeroFtSensor failed")
        if self._sensors is not None:
            stream = config.sensor_stream
            def idle():
                self._check_link()
                rc.kickWatchdog()

            try:
                self._sensors.zero(stream.bias_samples, stream.bias_timeout, stream.bias_request, idle=idle)
            except SensorTimeout as exc:
                raise UrFault("stale_sensor", str(exc)) from None
        tcp = rr.getActualTCPPose()
        pose = self.frame.anchor(tcp, start, config.task_frame.origin)
        off = math.hypot(pose.x - start.x, pose.y - start.y)
        if config.task_frame.origin is not None and off > config.task_frame.start_tolerance:
            raise config.error("task_frame.origin", f"the tray is {off:.3f} m from the start pose "
                                                    f"(tolerance {config.task_frame.start_tolerance:g} m): "
                                                    "move the robot to the start first")
        # The watchdog counts from its arming, and the arm holds still until the loop commands it:
        # armed last, then kicked once the controller is ready again (ur_rtde waits for that), so
        # the loop's first command finds it ready. Armed when the plant is made, it would fire while
        # the caller builds the rest of the trial; armed before the biases, their handshakes with
        # the controller (each a round trip through its period) would run under it too.
        if not rc.setWatchdog(config.watchdog_min_frequency):
            raise config.error("watchdog.min_frequency", "the controller refused the watchdog")
        rc.kickWatchdog()
        self.t0 = rr.getTimestamp()
        self._last_ts = None
        self.beeper.beep("grasp")
        self._t_start = rc.initPeriod()
        self._last_step = self._step_return = time.perf_counter()
        return self._read()

    def _check_link(self) -> None:
        """Both links up, or a link fault (latched): the control interface is not called again."""
        if self._link_down or not self._rc.isConnected():
            self._link_down = True
            raise UrFault("link", "the RTDE control link is down")
        if not self._rr.isConnected():
            self._link_down = True
            raise UrFault("link", "the RTDE receive link is down")
        if self._rtde_sockets is not None and self._rtde_sockets.dead():
            self._link_down = True
            raise UrFault("link", "the controller closed or reset the RTDE connection")

    def _check_safety(self) -> None:
        if self._rr.isEmergencyStopped():
            raise UrFault("emergency_stop", "the robot is emergency stopped")
        if self._rr.isProtectiveStopped():
            raise UrFault("protective_stop", "the robot is protective stopped")

    def _safety_or(self, kind: str, message: str) -> None:
        """Raise the safety stop behind a refusal if there is one, else `kind`. The control link
        sees a safety stop (program paused, commands refused) a period or so before the receive
        link's safety bits do: give those two periods to say so. The arm is held meanwhile."""
        deadline = time.perf_counter() + 2 * self.period
        while time.perf_counter() < deadline:
            self._check_safety()
            time.sleep(self.period / 8)
        self._check_safety()
        raise UrFault(kind, message)

    def _read(self) -> Sample:
        config, rr, frame = self.config, self._rr, self.frame
        self._check_link()
        ts = rr.getTimestamp()
        if self._last_ts is not None and ts <= self._last_ts:
            self._stale += 1
            if self._stale >= config.checks.stale_cycles:
                self._link_down = True  # a silent link: whether a command would get through is unknown
                raise UrFault("stale_timestamp", f"the robot's time stamp has not advanced for {self._stale} cycles")
        else:
            self._stale = 0
        self._last_ts = ts
        self._check_safety()
        if not self._rc.isProgramRunning():
            self._safety_or("script_stopped", "the control script is not running (watchdog, or stopped on the pendant)")

        tcp = rr.getActualTCPPose()
        pose = frame.tray_pose(tcp)
        twist = frame.tray_twist(rr.getActualTCPSpeed(), pose.yaw)
        t = ts - self.t0
        force_t = t
        forces = config.forces
        stale_after = 0.0
        if self._sensors is not None:
            self._sensors.poll()
            stale_after = config.sensor_stream.stale_after
        robot_spec, human_spec = forces["robot"], forces["human"]
        if robot_spec.source == "ur_tcp":
            robot = frame.grip_wrench(rr.getActualTCPForce(), robot_spec.sign)
        else:
            robot, age = self._sensor_wrench(robot_spec, pose.yaw, stale_after)
            force_t = t - age
        if human_spec.source == "udp":
            human, age = self._sensor_wrench(human_spec, pose.yaw, stale_after)
            force_t = min(force_t, t - age)
        else:
            human = ZERO_WRENCH

        limits = config.limits
        if robot.fx * robot.fx + robot.fy * robot.fy > limits.force * limits.force:
            raise UrFault("force", f"robot-side force {math.hypot(robot.fx, robot.fy):.1f} N exceeds "
                                   f"limits.force = {limits.force:g} N")
        gx, gy = frame.grip_position(tcp)
        if gx * gx + gy * gy > limits.workspace_radius * limits.workspace_radius:
            raise UrFault("workspace", f"the grip is {math.hypot(gx, gy):.3f} m from the task origin "
                                       f"(limits.workspace_radius = {limits.workspace_radius:g} m)")
        self._z = tcp[2]
        self._beeps(pose, human)
        return Sample(t, pose, twist, robot, human, max(force_t, 0.0))

    def _sensor_wrench(self, spec, tray_yaw: float, stale_after: float) -> tuple[Wrench, float]:
        sensors = self._sensors
        age = sensors.age(spec.sensor)
        if age > stale_after:
            refused = sensors.rejected and f"; datagrams refused: {sensors.rejected}"
            raise UrFault("stale_sensor", f"no reading from the {spec.sensor}-side sensor for "
                                          f"{age * 1000:.0f} ms (sensor_stream.stale_after = {stale_after * 1000:g} ms)"
                                          f"{refused or ''}")
        mount = self.config.sensor_stream.sensors[spec.sensor]
        reading = sensors.latest[spec.sensor]
        return self.frame.sensor_wrench(reading, mount.yaw, mount.sign * spec.sign, tray_yaw), age

    def _beeps(self, pose: Pose, human: Wrench) -> None:
        if not self._grasped:
            if human.fx * human.fx + human.fy * human.fy >= self.config.beeps.grasp_force ** 2:
                self._grasped = True
                self.beeper.beep("start")
        elif self.goals is not None:
            on = self.goals.at_goal(pose.x, pose.y)
            if on is not None and self._at_goal is None:
                self.beeper.beep("goal")
            self._at_goal = on

    def _command(self, twist: Twist) -> None:
        vx, vy, wz = twist
        if not (math.isfinite(vx) and math.isfinite(vy) and math.isfinite(wz)):
            raise UrFault("command", f"non-finite twist {tuple(twist)}")
        limits = self.config.limits
        speed = math.hypot(vx, vy)
        if speed > limits.speed:
            vx, vy = vx * limits.speed / speed, vy * limits.speed / speed
        wz = max(-limits.yaw_rate, min(limits.yaw_rate, wz))
        tf = self.config.task_frame
        xd = self.frame.tcp_speed_command(Twist(vx, vy, wz), self._z, tf.plane_hold_gain, tf.plane_hold_speed)
        # One RTDE write per cycle: speedL writes the command register the watchdog watches, so it
        # kicks the watchdog too. A write on a link that died since read() fails, and ur_rtde then
        # drops its socket from this thread while its receive thread polls it (the segfault seen
        # in kickWatchdog right after speedL): a second write per cycle doubles that window.
        self._check_link()
        if not self._rc.speedL(xd, limits.acceleration, 0.0):
            self._safety_or("command", "speedL was refused")

    def _step(self, dt: float) -> None:
        if abs(dt - self.period) > 1e-9:
            raise ValueError(f"UrPlant steps at the robot's period {self.period:g} s, not {dt:g} s")
        work = time.perf_counter() - self._step_return
        self._rc.waitPeriod(self._t_start)
        self._t_start = self._rc.initPeriod()
        now = time.perf_counter()
        period = now - self._last_step
        self._last_step = self._step_return = now
        self.stats.add(period, work, period > self.config.checks.overrun_factor * self.period)
