"""The audit's attack on loopback: while the adapter drives the emulated arm, a second process sends
well-formed tray-sensor datagrams for a 25 N human push from another port. The arm must not move
with them: its TCP path is the one of the same run without the forger, and the forged datagrams
are counted as refused. And with a shared key the emulator's signed stream drives the adapter."""

from __future__ import annotations

import ipaddress
import os
import socket
import subprocess
import sys
import time

import pytest

from proactive_hri.plant.protocol import Pose, Twist

from .conftest import HOST, PORTS_WAIT, free_udp_port

pytestmark = pytest.mark.hardware

PERIOD = 0.002
MASS, DAMPING = 10.0, 50.0  # the admittance the loop below runs: 25 N would settle at 0.5 m/s (limits.speed 0.3)

FORGER = r"""
import socket, sys, time
from proactive_hri.plant.ur.sensor_packet import pack_reading
host, port, bind_host = sys.argv[1], int(sys.argv[2]), sys.argv[3]
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.bind((bind_host, 0))  # the sensor source's address, or another, but never its port
seq = 2**31  # far above the real stream's sequence numbers
print("forging", flush=True)
deadline = time.monotonic() + 30
while time.monotonic() < deadline:
    for sensor in (0, 1):
        s.sendto(pack_reading(sensor, seq, 0.0, [25.0 if sensor == 1 else 0.0, 0, 0, 0, 0, 0]), (host, port))
    seq += 1
    time.sleep(0.0025)
"""


def _drive(plant, cycles: int, until: float = float("inf")) -> list:
    """The admittance on both tray forces, as a trial's loop closes it; the TCP's x, cycle by cycle,
    until the TCP has gone `until` along x (a loaded machine's slow cycles let the robot's own clock,
    and so the arm, run on between them: a push driven for a fixed count could leave the workspace)."""
    from proactive_hri.plant.ur import UrFault

    v, path = 0.0, []
    try:
        for _ in range(cycles):
            sample = plant.read()
            force = sample.robot_wrench.fx + sample.human_wrench.fx
            v = (MASS * v + PERIOD * force) / (MASS + PERIOD * DAMPING)
            plant.command(Twist(v, 0.0, 0.0))
            plant.step(PERIOD)
            path.append(sample.pose.x)
            if sample.pose.x > until:
                break
    except UrFault as fault:
        pytest.fail(f"the adapter stopped: {fault}")
    return path


def _forger(emu, bind_host: str) -> subprocess.Popen:
    child = subprocess.Popen([sys.executable, "-c", FORGER, "127.0.0.1", str(emu.sensor_port), bind_host],
                             stdout=subprocess.PIPE, text=True, cwd=os.getcwd())
    assert child.stdout.readline().strip() == "forging"
    return child


@pytest.mark.parametrize("bind_host", [HOST, "127.0.0.1"], ids=["source-address-other-port", "other-address"])
def test_forged_readings_do_not_move_the_arm(emu, ur_config, bind_host):
    from proactive_hri.plant.ur import UrPlant

    with UrPlant(ur_config()) as plant:
        plant.reset(Pose())
        clean = _drive(plant, 500)
        assert "sensor_rejected" not in plant.report()
    child = _forger(emu, bind_host)
    try:
        with UrPlant(ur_config()) as plant:
            plant.reset(Pose())  # the bias too is taken with the forger sending
            forged = _drive(plant, 500)
            report = plant.report()
    finally:
        child.kill()
        child.wait(5)
    assert report["sensor_rejected"]["sender"] > 0 and set(report["sensor_rejected"]) == {"sender"}, report
    assert max(map(abs, clean)) < 1e-6  # nobody pushes: the arm holds still ...
    assert max(map(abs, forged)) < 1e-6, max(map(abs, forged))  # ... and the forger changes nothing


def test_the_same_push_from_the_sensor_moves_the_arm(emu, ur_config):
    """The control: the loop above does move the arm when the push is real, so the test above can fail."""
    from proactive_hri.plant.ur import UrPlant

    with UrPlant(ur_config()) as plant:
        plant.reset(Pose())
        emu.control.request("set_sensor", sensor=1, wrench=[25.0, 0, 0, 0, 0, 0])
        path = _drive(plant, 500, until=0.05)
    assert path[-1] > 0.05


def test_a_signed_stream_drives_the_adapter_and_an_unsigned_one_does_not(tmp_path, ur_config):
    from proactive_hri.plant.ur import UrFault, UrPlant
    from proactive_hri.plant.ur.emulator import EmulatorOptions, EmulatorProcess, ports_free

    host = str(ipaddress.ip_address(HOST) + 6)
    if ports_free(host, within=PORTS_WAIT):
        pytest.skip(f"UR emulator ports unavailable on {host}")
    key = tmp_path / "sensor.key"
    key.write_text(os.urandom(32).hex() + "\n")
    key.chmod(0o600)
    port = free_udp_port()
    overrides = {"robot.host": host, "sensor_stream.source.host": host, "sensor_stream.port": port}
    with EmulatorProcess(EmulatorOptions(host=host, sensor_target=("127.0.0.1", port),
                                         sensor_key_file=str(key))) as em:
        with UrPlant(ur_config({**overrides, "sensor_stream.key_file": str(key)})) as plant:
            plant.reset(Pose())
            em.control.request("set_sensor", sensor=1, wrench=[5.0, 0, 0, 0, 0, 0])
            path = _drive(plant, 300)
            assert "sensor_rejected" not in plant.report()
        assert path[-1] > 0.005  # the signed readings were read
        log = [what for _, what in em.control.state()["log"]]
        assert "bias requested for sensor 0" in log and "bias requested for sensor 1" in log, log[-10:]
        from proactive_hri.plant.ur.sensor_packet import pack_bias_request

        forger = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            for data in (pack_bias_request(1), pack_bias_request(1, 2**40, b"a key of sixteen bytes")):
                forger.sendto(data, (host, 5006))  # the emulated Pi's port: an unsigned and a mis-signed request
            refused = lambda: em.control.state()["refused"].get("sensor", 0)  # noqa: E731
            deadline = time.monotonic() + 5
            while refused() < 2 and time.monotonic() < deadline:
                time.sleep(0.01)
            assert refused() == 2
        finally:
            forger.close()
        other = tmp_path / "other.key"
        other.write_text(os.urandom(32).hex())
        other.chmod(0o600)
        with UrPlant(ur_config({**overrides, "sensor_stream.key_file": str(other)})) as plant:
            with pytest.raises(UrFault, match=r"stale_sensor.*'mac': \d+"):
                plant.reset(Pose())  # no reading passes: the bias never completes
        assert not em.control.state()["program_running"]


def test_a_whole_trial_with_a_forger_reaches_the_persons_goal_and_counts_the_forgeries(emu, kcg_with_a_person):
    """The audit's trial: KCG on the emulated UR10e, the person pushing 6 N toward g2, a forger
    sending 25 N toward g3 throughout. The trial ends on g2 as without the forger, and its summary
    counts the forged datagrams."""
    child = subprocess.Popen([sys.executable, "-c", FORGER.replace("[25.0 if sensor == 1 else 0.0, 0,",
                                                                   "[0.0, 25.0 if sensor == 1 else 0.0,"),
                              "127.0.0.1", str(emu.sensor_port), emu.host], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "forging"
        result = kcg_with_a_person.run()
    finally:
        child.kill()
        child.wait(5)
    summary = result.summary()
    assert summary["outcome"] == "nominal" and summary["goal_reached"] == "g2", summary
    assert summary["plant"]["sensor_rejected"]["sender"] > 0, summary.get("plant")
