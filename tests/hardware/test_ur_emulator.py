"""The UR adapter against the loopback emulator, through the real ur_rtde client.

Serial by nature (one set of UR ports); each test is bounded by the conftest's hard deadline.
Times compared across the two processes are the controller's own clock: the emulator's event
log and the adapter's samples both read the RTDE time stamp.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from proactive_hri.plant.protocol import Pose, Twist

from .conftest import FREEZE_TOLERANT, PORTS_WAIT, UNREACHABLE

pytestmark = pytest.mark.hardware

PERIOD = 0.002
# The watchdog the client processes below arm: long enough to outlast a frozen or loaded machine
# before the kill (the conftest's FREEZE_TOLERANT), timed after it.
WATCHDOG = 1.0 / FREEZE_TOLERANT["watchdog.min_frequency"]


def _events(em, text: str) -> list[float]:
    return [t for t, what in em.control.state()["log"] if text in what]


def _wait(predicate, timeout: float = 2.0, every: float = 0.01):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(every)
    return predicate()


def _loop(plant, twist: Twist, cycles: int):
    """Run read -> command -> step; return (samples, fault or None)."""
    from proactive_hri.plant.ur import UrFault

    samples = []
    try:
        for _ in range(cycles):
            samples.append(plant.read())
            plant.command(twist)
            plant.step(PERIOD)
    except UrFault as fault:
        return samples, fault
    return samples, None


def test_connect_and_stream(emu, ur_config):
    from proactive_hri.plant.ur import UrPlant

    with UrPlant(ur_config()) as plant:
        assert plant.robot_info["version"][:2] == (5, 11)
        first = plant.reset(Pose(0.0, 0.0, 0.0))
        assert first.pose == pytest.approx(Pose(0.0, 0.0, 0.0), abs=1e-9)
        samples, fault = _loop(plant, Twist(), 100)
        assert fault is None
        times = [s.t for s in samples]
        steps = [b - a for a, b in zip(times, times[1:])]
        # The robot's clock moves in whole 2 ms periods, never back. How many pass between two reads
        # depends on how the client was scheduled (none, on a loaded machine, when it read twice in one
        # period; the stale-timestamp check, tested on its own, bounds how long that may last).
        assert all(step >= -1e-9 and abs(step / PERIOD - round(step / PERIOD)) < 1e-3 for step in steps), steps
        assert times[-1] > times[0]
        assert all(s.force_t <= s.t for s in samples)
        assert plant.stats.cycles == 100
    state = emu.control.state()
    assert not state["program_running"]  # close stopped the script


def test_admittance_loop_converges_to_force_over_damping(emu, ur_config):
    """M a + B v = F at 500 Hz, F from the robot-side tray sensor: the tray settles at F / B."""
    from proactive_hri.plant.ur import UrPlant

    mass, damping, force = 10.0, 50.0, 5.0
    with UrPlant(ur_config()) as plant:
        plant.reset(Pose())  # biased with no force on the tray
        emu.control.request("set_sensor", sensor=0, wrench=[-force, 0, 0, 0, 0, 0])  # robot sensor sign is -1
        v = 0.0
        sample = None
        for _ in range(750):  # 1.5 s = 7.5 time constants M / B
            sample = plant.read()
            v = (mass * v + PERIOD * sample.robot_wrench.fx) / (mass + PERIOD * damping)
            plant.command(Twist(v, 0.0, 0.0))
            plant.step(PERIOD)
        assert sample.robot_wrench.fx == pytest.approx(force, abs=1e-9)
        assert v == pytest.approx(force / damping, rel=0.01)
        assert sample.twist.vx == pytest.approx(force / damping, rel=0.03)  # the tool's measured speed
        assert abs(sample.twist.vy) < 1e-6 and abs(sample.pose.yaw) < 1e-6
        assert sample.pose.x > 0.05


def test_protective_stop_stops_within_one_cycle(emu, ur_config):
    from proactive_hri.plant.ur import UrPlant

    with UrPlant(ur_config()) as plant:
        plant.reset(Pose())
        _, fault = _loop(plant, Twist(0.05, 0.0, 0.0), 100)
        assert fault is None
        emu.control.request("protective_stop")
        protective_at = _events(emu, "protective stop")[-1]
        samples, fault = _loop(plant, Twist(0.05, 0.0, 0.0), 50)
        assert fault is not None and fault.kind == "protective_stop", (fault, emu.control.state()["log"][-6:])
        stopped = _wait(lambda: _events(emu, "program stopped: dashboard stop"))
        assert stopped, "the adapter did not stop the program"
        # Found in the first cycle that can see it: no sample read before the fault is newer than
        # the stop. (How many controller periods the stop then takes to land is the scheduling of
        # a loaded machine, not the adapter's: ur-bench measures it.)
        assert all(s.t + plant.t0 <= protective_at + 1e-6 for s in samples)
        assert stopped[-1] >= fault.robot_time - 1e-6
        with pytest.raises(Exception):
            plant.command(Twist())  # a stopped plant refuses to move
    assert _wait(lambda: max(map(abs, emu.control.state()["speed"])) == 0.0)


def test_stale_sensor_stops_within_one_cycle(emu, ur_config):
    from proactive_hri.plant.ur import UrPlant

    with UrPlant(ur_config({"sensor_stream.stale_after": 0.1})) as plant:  # the emulator config's own
        plant.reset(Pose())
        _, fault = _loop(plant, Twist(0.05, 0.0, 0.0), 100)
        assert fault is None
        emu.control.request("pause_sensor", seconds=1.0)
        samples, fault = _loop(plant, Twist(0.05, 0.0, 0.0), 100)
        assert fault is not None and fault.kind == "stale_sensor"
        speed_stop = _wait(lambda: _events(emu, "speed stop"))
        assert "speedStop sent" in str(fault) and speed_stop and speed_stop[-1] >= fault.robot_time - 1e-6
        assert plant.stats.cycles >= 100
    assert _wait(lambda: max(map(abs, emu.control.state()["speed"])) == 0.0)


DROPPED_LINK_CHILD = r"""
import json, sys, time
from proactive_hri.plant.protocol import Pose, Twist
from proactive_hri.plant.ur import UrFault, UrPlant, load_hardware_config
config = load_hardware_config(sys.argv[1], {"robot.host": sys.argv[2], "forces.robot": {"source": "ur_tcp"},
                                            "forces.human": {"source": "none"}, **json.loads(sys.argv[3])})
plant = UrPlant(config)
plant.reset(Pose())
k, fault = 0, None
try:
    while k < 5000:
        plant.read(); plant.command(Twist(0.05, 0.0, 0.0)); plant.step(0.002)
        k += 1
        if k == 100:
            print("moving", flush=True)
except UrFault as exc:
    fault = exc
started = time.monotonic()
plant.close()
print("fault", fault.kind if fault else None, round(time.monotonic() - started, 3), flush=True)
"""


def test_dropped_link_stops_the_arm(emu):
    """The client runs in its own process: ur_rtde's C++ side has been seen to crash (SIGSEGV) in
    `speedL` when the link dies mid-call. The arm must stop either way, by the adapter's fault
    handling or, if the client crashed, by the UR watchdog it armed."""
    child = subprocess.Popen([sys.executable, "-c", DROPPED_LINK_CHILD, str(emu.config_path), emu.host,
                              json.dumps(FREEZE_TOLERANT)],
                             stdout=subprocess.PIPE, text=True, cwd=os.getcwd())
    try:
        assert child.stdout.readline().strip() == "moving"
        # Down far longer than the watchdog: it, not a stop sent once the link is back, stops the
        # arm, however slowly a loaded machine lets the emulated controller's clock run.
        down = 8 * WATCHDOG
        emu.control.request("drop_link", seconds=down)
        out, _ = child.communicate(timeout=10)
        dropped = _events(emu, "link dropped")[-1]
        if child.returncode == 0:
            # ur_rtde prints its own reconnect messages to stdout too
            _, kind, close_s = [line for line in out.splitlines() if line.startswith("fault ")][-1].split()
            assert kind in ("link", "stale_timestamp")
            assert float(close_s) < 3.0  # nothing can be sent: close must not block on the dead link
        else:
            assert child.returncode < 0, out  # killed by a signal inside ur_rtde, not a Python error
        # The watchdog stops the program once the link is down (plus writes taken in as it dropped). On a
        # loaded machine the adapter may have found its own fault first (its reads stale before the drop)
        # and stopped the program itself while the link was up: stopped as well, and earlier.
        # (Waited for longer than the drop: a loaded machine may run the emulated controller's clock slow.)
        stopped = _wait(lambda: _events(emu, "program stopped"), timeout=5.0)
        state = emu.control.state()
        assert stopped and stopped[-1] - dropped <= WATCHDOG + 0.05, \
            (state["t"], state["watchdog"], state["overruns"], state["log"], out)
        assert _wait(lambda: max(map(abs, emu.control.state()["speed"])) == 0.0)
        _wait(lambda: not emu.control.state()["link_dropped"], timeout=down + 1.0)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait(5)


CHILD = r"""
import json, sys
from proactive_hri.plant.protocol import Pose, Twist
from proactive_hri.plant.ur import UrPlant, load_hardware_config
config = load_hardware_config(sys.argv[1], {"robot.host": sys.argv[2], "forces.robot": {"source": "ur_tcp"},
                                            "forces.human": {"source": "none"}, **json.loads(sys.argv[3])})
plant = UrPlant(config)
plant.reset(Pose())
k = 0
while True:
    plant.read(); plant.command(Twist(0.05, 0.0, 0.0)); plant.step(0.002)
    k += 1
    if k == 100:
        print("moving", flush=True)
"""


def test_watchdog_stops_the_arm_when_the_client_is_killed(emu):
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(emu.config_path), emu.host, json.dumps(FREEZE_TOLERANT)],
                             stdout=subprocess.PIPE, text=True, cwd=os.getcwd())
    try:
        assert child.stdout.readline().strip() == "moving"
        # speedL ramps the tool up at the configured acceleration: wait until it is at speed
        assert _wait(lambda: abs(emu.control.state()["speed"][0] - 0.05) <= 1e-6), emu.control.state()["speed"]
        killed_at = emu.control.state()["t"]
        child.send_signal(signal.SIGKILL)
        child.wait(5)
        watchdog = _wait(lambda: _events(emu, "program stopped: watchdog"))
        assert watchdog, "the emulated arm kept moving after its client died"
        assert watchdog[-1] - killed_at <= WATCHDOG + 0.05  # plus the kill's latency
        assert _wait(lambda: max(map(abs, emu.control.state()["speed"])) == 0.0)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait(5)


def test_unreachable_host_is_one_clear_line(emu, ur_config):
    from proactive_hri.plant.ur import HardwareError, UrPlant

    config = ur_config({"robot.host": UNREACHABLE, "robot.connect_timeout": 0.5})
    with pytest.raises(HardwareError) as info:
        UrPlant(config)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(str(config.path)) and "robot.host" in message and UNREACHABLE in message
    assert isinstance(info.value, ValueError)


def test_wrong_model_is_refused_before_anything_moves(emu, ur_config):
    from proactive_hri.plant.ur import HardwareError, UrPlant

    with pytest.raises(HardwareError, match="robot.model"):
        UrPlant(ur_config({"robot.model": "UR5"}))
    assert not emu.control.state()["program_running"]


def test_wrong_controller_version_is_refused(ur_config):
    from proactive_hri.plant.ur import HardwareError, UrPlant
    from proactive_hri.plant.ur.emulator import EmulatorOptions, EmulatorProcess, ports_free

    host = "127.0.0.44"
    if ports_free(host, within=PORTS_WAIT):
        pytest.skip(f"UR emulator ports unavailable on {host}")
    with EmulatorProcess(EmulatorOptions(host=host, version=(3, 15, 7, 106331))) as old:
        with pytest.raises(HardwareError, match=r"robot\.controller\.min_version: .*PolyScope 3\.15\.7"):
            UrPlant(ur_config({"robot.host": host}))
        assert not old.control.state()["program_running"]
