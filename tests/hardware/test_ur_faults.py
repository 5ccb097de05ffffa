"""Faults of the robot link, end to end through `proactive` in its own process: whatever fails,
the user gets one line and an exit code (1: the robot stopped or could not be driven; 2: a bad
argument), never a traceback, and the arm a stop.

Each emulator here runs on a loopback address whose UR ports are free when it starts (127.0.0.100
to .254, past the fixed ones the other hardware tests use), so these tests run beside the conftest's
emulator and beside another run of the suite on a shared machine, and never skip for a busy address.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import random
import signal
import subprocess
import sys
import time

import pytest

from proactive_hri.plant.ur.sim_controller import SPEEDL

from .conftest import EMULATOR_CONFIG, FREEZE_TOLERANT, HOST, ROOT, UNREACHABLE, _skip_reason

pytestmark = pytest.mark.hardware

HOSTS = [f"127.0.0.{x}" for x in range(100, 255)]  # where these tests' emulators may run
KILLS = 8  # kills, one in each eighth of the loop's first 0.1 s


PROACTIVE = [sys.executable, "-m", "proactive_hri"]  # the console script (runtime.cli.main from the checkout's root
# imported a second copy of the command line's modules beside the package's)


def _proactive(*args, timeout: float = 20.0, tmp=None) -> subprocess.CompletedProcess:
    return subprocess.run([*PROACTIVE, *args], capture_output=True, text=True, timeout=timeout, cwd=ROOT,
                          env=_env(tmp))


def _env(tmp) -> dict | None:
    """ur_rtde's console log (plant/ur/native_output.py) lands in the test's tmp directory."""
    return None if tmp is None else {**os.environ, "TMPDIR": str(tmp)}


def _one_line(stream: str) -> str:
    lines = stream.strip().splitlines()
    assert len(lines) == 1, stream
    assert "Traceback" not in stream and "Segmentation" not in stream
    return lines[0]


def _trial(tmp_path, host: str, duration: float = 20.0) -> str:
    """A trial config on the emulator at `host`, forces from the UR's TCP sensor (no UDP stream),
    with silence checks that outlast a frozen machine: these tests time none of them."""
    path = tmp_path / "trial.yaml"
    text = (ROOT / "specs" / "trials" / "ur10e_kcg.yaml").read_text()
    overrides = {"forces.robot": {"source": "ur_tcp"}, "forces.human": {"source": "none"}, **FREEZE_TOLERANT}
    text = text.replace("  hardware: specs/hardware/ur10e.yaml",
                        f"  hardware: {EMULATOR_CONFIG}\n  host: {host}\n  overrides: {json.dumps(overrides)}")
    text = text.replace("limits: {duration: 30.0}", f"limits: {{duration: {duration}}}")
    path.write_text(text)
    return str(path)


def _emulator(**options):
    """An emulator on a loopback address whose UR ports (fixed: ur_rtde cannot be pointed elsewhere)
    nobody holds; its address is `em.options.host`. A busy address, another run's on a shared
    machine, is passed over; so is one taken between the look and the emulator's bind."""
    from proactive_hri.plant.ur.emulator import EmulatorOptions, EmulatorProcess, ports_free

    if importlib.util.find_spec("rtde_control") is None:
        pytest.skip(_skip_reason(HOST))  # what it says first: ur_rtde is not installed
    start = os.getpid() % len(HOSTS)  # runs side by side begin their search at different addresses
    tried = []
    for host in HOSTS[start:] + HOSTS[:start]:
        if host in (HOST, UNREACHABLE) or ports_free(host) is not None:
            continue
        try:
            return EmulatorProcess(EmulatorOptions(host=host, **options)).start()
        except RuntimeError as exc:  # its bind lost a race for the address
            tried.append(f"{host}: {exc}")
            if len(tried) == 3:
                break
    pytest.fail(f"no UR emulator could start on 127.0.0.100 to .254: {'; '.join(tried) or 'every address is busy'}")


def test_a_busy_address_is_passed_over_not_skipped():
    """Another run's emulator holds the address this run would try first: the emulator starts on the next."""
    import socket

    from proactive_hri.plant.ur.emulator import DASHBOARD_PORT, ports_free

    start = os.getpid() % len(HOSTS)
    first = next(h for h in HOSTS[start:] + HOSTS[:start] if h not in (HOST, UNREACHABLE) and ports_free(h) is None)
    holder = socket.socket()
    holder.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        holder.bind((first, DASHBOARD_PORT))
        holder.listen()
        em = _emulator()
        try:
            assert em.options.host != first and em.options.host in HOSTS
            assert em.control.state()["program_running"] is not None  # it answers on its own address
        finally:
            em.stop()
    finally:
        holder.close()


def _wait(predicate, timeout: float):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.01)
    return False


def _wait_on(client, predicate, timeout: float) -> bool:
    """`predicate` came true while `client` ran. The client's start-up (imports, the trial's build,
    ur_rtde's handshakes) is CPU a loaded machine hands out slowly: a fixed few seconds for it made
    this test fail with nothing wrong but the load; so the wait ends when the client does, or after
    `timeout`, which is the hard deadline's margin, not a speed the test claims."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and client.poll() is None:
        if predicate():
            return True
        time.sleep(0.01)
    return predicate()


KILL_WAIT = 40.0  # s for each of arming and looping; the test's deadline below covers both and the kill


# ---- the emulator killed mid-trial ----
@pytest.mark.deadline(2 * KILL_WAIT + 30)
@pytest.mark.parametrize("run", range(KILLS))
def test_emulator_killed_mid_trial(run, tmp_path):
    """SIGKILL the controller while the arm moves under the armed watchdog: one line, exit 1, and
    the line says how the arm was stopped (RTDE's speedStop, or with the link gone the watchdog)."""
    em = _emulator()
    trial = _trial(tmp_path, em.options.host)
    client = subprocess.Popen([*PROACTIVE, "run", trial], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True, cwd=ROOT, env=_env(tmp_path))

    def ended(what: str) -> str:  # a client that ended first says why; one still starting says how long
        if client.poll() is None:
            return f"{what} within {KILL_WAIT:g} s (the client still running)"
        return f"{what}: the client ended first, exit {client.returncode}: {client.communicate()[1][-2000:]}"

    try:
        armed = _wait_on(client, lambda: em.control.state()["watchdog"] is not None, KILL_WAIT)
        assert armed, ended("the trial never armed the watchdog")
        # the loop has begun (a speedL after the reset's own), not still the setup after arming
        looping = _wait_on(client, lambda: em.control.state()["commands"].get(str(SPEEDL), 0) > 1, KILL_WAIT)
        assert looping, ended("the trial never commanded the arm")
        time.sleep((run + random.Random(run).random()) * 0.1 / KILLS)  # somewhere in the 500 Hz loop, each run its own slice
        em.process.send_signal(signal.SIGKILL)
        out, err = client.communicate(timeout=10)
    finally:
        if client.poll() is None:
            client.kill()
            client.wait(5)
        em.stop()
    assert client.returncode == 1, (client.returncode, err)
    line = _one_line(err)
    # link: a connection seen closed or down; stale_timestamp: the robot clock stalled first (a
    # Python emulator starved of CPU dies quietly too); command: the kill landed between the link
    # check and the write, so ur_rtde refused the speedL itself (the stop path is the same)
    assert line.startswith(("proactive run: the robot stopped: UR stopped (link)",
                            "proactive run: the robot stopped: UR stopped (stale_timestamp)",
                            "proactive run: the robot stopped: UR stopped (command): speedL was refused; link down")), line
    assert "speedStop sent" in line or "the UR watchdog stops the arm" in line, line


# ---- the watchdog armed when the arm is driven ----
def test_the_time_before_reset_does_not_count_against_the_watchdog():
    """The watchdog counts from its arming, so the plant arms it at reset, when the arm is first
    driven: a caller may take any time between making the plant and resetting it. (Armed when the
    plant is made, it fires while the runtime builds the rest of the trial, which takes about as
    long as the emulator config's 20 ms watchdog: the kill test above then found no loop to kill.)"""
    from proactive_hri.plant.protocol import Pose, Twist
    from proactive_hri.plant.ur import UrPlant
    from proactive_hri.plant.ur.config import load_hardware_config

    em = _emulator()
    try:
        config = load_hardware_config(EMULATOR_CONFIG, {"robot.host": em.options.host, **FREEZE_TOLERANT,
                                                        "forces.robot": {"source": "ur_tcp"},
                                                        "forces.human": {"source": "none"}})
        with UrPlant(config) as plant:
            assert em.control.state()["watchdog"] is None, "armed before the arm is driven"
            time.sleep(4 / config.watchdog_min_frequency)  # the caller builds its trial: 4 watchdog periods
            plant.reset(Pose())
            for _ in range(50):
                plant.read()
                plant.command(Twist())
                plant.step(config.period)
            state = em.control.state()
            assert state["program_running"] and state["watchdog"] is not None, state["log"][-5:]
    finally:
        em.stop()


# ---- ur_rtde's constructors failing ----
@pytest.mark.parametrize("fault, words", [
    ("local_mode", "remote control"),
    ("registers_in_use", "already in use"),
    ("outputs_not_found", "receive interface"),
    ("refuse_script", "Failed to start control script"),
])
def test_ur_rtde_constructor_failure_is_one_line_exit_1(fault, words, tmp_path):
    em = _emulator(faults=(fault,))
    host = em.options.host
    try:
        result = _proactive("run", _trial(tmp_path, host), "--dry-run", tmp=tmp_path)
        state = em.control.state()
    finally:
        em.stop()
    assert result.returncode == 1, result.stderr
    line = _one_line(result.stderr)
    assert line.startswith("proactive run: the robot stopped: UR stopped (connect): ur_rtde's ") and words in line
    assert host in line
    assert not state["program_running"]


# ---- the emulator binds loopback only ----
@pytest.mark.parametrize("args, words", [
    (["--host", "0.0.0.0"], "not a loopback address"),
    (["--host", "192.0.2.1"], "not a loopback address"),  # TEST-NET-1: never routed
    (["--sensor-target", "192.0.2.1:5005"], "not a loopback address"),
    (["--host", "ur-lab"], "not an IPv4 address"),  # refused without a DNS lookup
])
def test_emulator_refuses_a_non_loopback_address_without_allow_remote(args, words):
    result = _proactive("ur-emulator", *args, timeout=10)
    assert result.returncode == 2
    line = _one_line(result.stderr)
    assert line.startswith("proactive ur-emulator: ") and words in line
    if "loopback" in words:
        assert "--allow-remote" in line


def test_allow_remote_lets_a_non_loopback_address_pass_the_check():
    from proactive_hri.plant.ur.emulator import EmulatorOptions, check_options

    check_options(EmulatorOptions(host="0.0.0.0", allow_remote=True, sensor_target=("192.0.2.1", 5005)))
    with pytest.raises(ValueError, match="loopback"):
        check_options(EmulatorOptions(host="0.0.0.0"))


# ---- the UR commands' own arguments ----
@pytest.mark.parametrize("args, words", [
    (["ur-bench", "--seconds", "-1"], "--seconds"),
    (["ur-bench", "--seconds", "0"], "--seconds"),
    (["ur-bench", "--seconds", "nan"], "--seconds"),
    (["ur-bench", "--seconds", "inf"], "--seconds"),
    (["ur-bench", "--seconds", "1e12"], "--seconds"),
    (["ur-bench", "--seconds", "ten"], "--seconds"),
    (["ur-bench", "--link-drop", "0"], "--link-drop"),
    (["ur-bench", "--link-drop", "2.5"], "--link-drop"),
    (["ur-bench", "--link-drop", "100000"], "--link-drop"),
    (["ur-emulator", "--port-base", "60000"], "outside 1-65535"),
    (["ur-emulator", "--port-base", "-40000"], "outside 1-65535"),
    (["ur-emulator", "--port-base", "ten"], "--port-base"),
    (["ur-emulator", "--version", "5.x"], "--version"),
    (["ur-emulator", "--version", "1.2.3.4.5"], "--version"),
    (["ur-emulator", "--sensor-target", "127.0.0.1"], "HOST:PORT"),
    (["ur-emulator", "--sensor-target", "127.0.0.1:99999"], "outside 1-65535"),
    (["ur-emulator", "--fault", "bogus"], "unknown fault"),
    (["run", "specs/trials/ur10e_kcg.yaml", "--host", "", "--hardware", str(EMULATOR_CONFIG)], "--host"),
    (["run", "specs/trials/ur10e_kcg.yaml", "--host", " 127.0.0.1", "--hardware", str(EMULATOR_CONFIG)], "--host"),
    (["run", "specs/trials/ur10e_kcg.yaml", "--host", "127.0.0.1", "--hardware", ""], "--hardware"),
    (["run", "specs/trials/ur10e_kcg.yaml", "--host", "127.0.0.1", "--hardware", "nope.yaml"], "no such file"),
    (["run", "specs/trials/kcg.yaml", "--host", "127.0.0.1"], "need --plant ur"),
    (["run", "specs/trials/kcg.yaml", "--dry-run"], "need --plant ur"),
])
def test_bad_ur_argument_is_one_line_exit_2(args, words):
    started = time.monotonic()
    result = _proactive(*args, timeout=10)
    assert result.returncode == 2, (result.returncode, result.stderr)
    line = _one_line(result.stderr)
    assert line.startswith(f"proactive {args[0]}: ") and words in line, line
    assert time.monotonic() - started < 10


@pytest.mark.deadline(75)
def test_link_drop_bench_reports_figures(tmp_path):
    """`ur-bench --link-drop` runs and prints its figures (the numbers themselves are the bench's).
    It takes 2.5 s of CPU and about 11 s on a machine at load 24; 20 s was exceeded with one more core
    kept busy, so the bound is a hang's, not a speed."""
    reason = _skip_reason("127.0.0.45")
    if reason:
        pytest.skip(reason)
    result = _proactive("ur-bench", "--link-drop", "1", "--json", timeout=60)
    assert result.returncode == 0, result.stderr
    figures = json.loads(result.stdout)
    assert figures["ur_link_drop_runs"] == 1 and sum(figures["ur_link_drop_endings"].values()) == 1
    assert all(math.isfinite(v) for k, v in figures.items() if k.endswith("_ms"))
