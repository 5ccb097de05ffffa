"""The UR adapter's parts that need no robot, no emulator and no ur_rtde: config checks, frames,
the RTDE wire format (against a raw-socket client) and the emulator's controller model."""

from __future__ import annotations

import math
import socket
import struct
import threading

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from proactive_hri.plant.protocol import Pose, Twist
from proactive_hri.plant.ur import HardwareConfigError, check_limits, load_hardware_config
from proactive_hri.plant.ur import rtde_wire as wire
from proactive_hri.plant.ur.frames import TaskFrame, tool_yaw
from proactive_hri.plant.ur.sensor_packet import pack_reading, unpack_reading
from proactive_hri.plant.ur.sim_controller import (MAX_TOOL_ROTATION, MAX_TOOL_SPEED, SimController,
                                                    matrix_to_rotvec, rotvec_to_matrix)

from .conftest import EMULATOR_CONFIG, PORTS_WAIT, ROOT  # noqa: F401  (pytest puts tests/hardware on the path)

UR10E = ROOT / "specs" / "hardware" / "ur10e.yaml"


# ---- config ----
def test_shipped_configs_load():
    for path in (UR10E, EMULATOR_CONFIG):
        config = load_hardware_config(path)
        assert config.period == pytest.approx(0.002)
        assert config.limits.speed <= config.safety.tool_speed <= config.robot.capabilities.tool_speed


@pytest.mark.parametrize("overrides, key, words", [
    ({"limits.speed": 0.8}, "limits.speed", "exceeds safety.tool_speed"),
    ({"safety.tool_speed": 2.0}, "safety.tool_speed", "exceeds robot.capabilities.tool_speed"),
    ({"limits.force": 150.0}, "limits.force", "exceeds safety.tool_force"),
    ({"limits.yaw_rate": 4.0}, "limits.yaw_rate", "exceeds robot.capabilities.yaw_rate"),
    ({"watchdog.min_frequency": 1000.0}, "watchdog.min_frequency", "exceeds robot.frequency"),
    ({"limits.bogus": 1.0}, "limits.bogus", "unknown key"),
    ({"limits.speed": -0.1}, "limits.speed", "must be > 0"),
    ({"limits.speed": "fast"}, "limits.speed", "expected a number"),
    ({"forces.robot": {"source": "magic"}}, "forces.robot.source", "expected one of"),
    ({"forces.human": {"source": "udp", "sensor": "left"}}, "forces.human.sensor", "no sensor 'left'"),
    ({"robot.controller.min_version": "five"}, "robot.controller.min_version", "not a version"),
    ({"sensor_stream.stale_after": 0.001}, "sensor_stream.stale_after", "one sensor period"),
    ({"task_frame.origin": "there"}, "task_frame.origin", "expected `start` or [x, y]"),
])
def test_bad_config_is_one_line_with_file_line_and_key(overrides, key, words):
    with pytest.raises(HardwareConfigError) as info:
        load_hardware_config(UR10E, overrides)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{UR10E}:") and f": {key}: " in message and words in message
    assert info.value.hardware_key == key and isinstance(info.value, ValueError)


def test_trial_limits_must_fit_the_hardware_limits():
    config = load_hardware_config(UR10E)
    check_limits(config, {"speed": 0.2, "acceleration": 0.5})
    with pytest.raises(HardwareConfigError, match=r"limits\.speed: the trial's speed 0.5 exceeds this limit"):
        check_limits(config, {"speed": 0.5})


def test_missing_file_and_bad_yaml(tmp_path):
    with pytest.raises(HardwareConfigError, match="no such file"):
        load_hardware_config(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: [unclosed\n")
    with pytest.raises(HardwareConfigError, match="YAML syntax"):
        load_hardware_config(bad)


def test_a_second_block_further_down_cannot_raise_the_limits(tmp_path):
    """Last-one-wins would let a `limits:` at the bottom silently override the one at the top."""
    text = UR10E.read_text()
    doubled = tmp_path / "doubled.yaml"
    doubled.write_text(text + "\nlimits:\n  speed: 0.5\n")
    with pytest.raises(HardwareConfigError, match=r"doubled.yaml:\d+:\d+: duplicate key 'limits'"):
        load_hardware_config(doubled)


@pytest.mark.parametrize("text, where", [
    ("", "robot"), ("robot: null\n", "robot"), ("- 1\n- 2\n", "the file is a list, not a hardware config"),
])
def test_an_empty_or_shapeless_file_is_one_error(tmp_path, text, where):
    path = tmp_path / "empty.yaml"
    path.write_text(text)
    with pytest.raises(HardwareConfigError, match=where):
        load_hardware_config(path)


def test_a_non_finite_sensor_yaw_is_refused(tmp_path):
    path = tmp_path / "nan.yaml"
    path.write_text(UR10E.read_text().replace("robot: {id: 0, yaw: 0.0,", "robot: {id: 0, yaw: .nan,"))
    with pytest.raises(HardwareConfigError, match=r"sensor_stream.sensors.robot.yaw: expected an angle"):
        load_hardware_config(path)


# ---- frames ----
def _tcp(x, y, z, yaw, down=True):
    """A TCP pose with the tool's x axis at `yaw` in the base plane (tool z down or up)."""
    rz = [[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]]
    flip = [[1, 0, 0], [0, -1, 0], [0, 0, -1]] if down else [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    m = [[sum(rz[i][k] * flip[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    import numpy as np

    return [x, y, z, *matrix_to_rotvec(np.array(m))]


@pytest.mark.parametrize("down", [True, False])
@pytest.mark.parametrize("yaw", [0.0, 0.7, -2.5, math.pi - 1e-3])
def test_tool_yaw_from_rotation_vector(yaw, down):
    assert tool_yaw(*_tcp(0, 0, 0, yaw, down)[3:]) == pytest.approx(yaw, abs=1e-9)


def test_frame_maps_pose_twist_and_command_both_ways():
    g = 0.2275
    frame = TaskFrame(x_axis_yaw=math.pi / 2, grip_offset=g)  # task x = base y
    start = Pose(0.0, 0.0, 0.0)
    pose = frame.anchor(_tcp(0.6, 0.1, 0.3, math.pi / 2), start, None)
    assert pose == pytest.approx(start, abs=1e-12)
    # The grip moves +0.1 m along base y = task x, the tool turns 0.2 rad: the centre follows.
    later = frame.tray_pose(_tcp(0.6, 0.2, 0.3, math.pi / 2 + 0.2))
    assert later.yaw == pytest.approx(0.2)
    assert later.x == pytest.approx(0.1 + g - g * math.cos(0.2))
    assert later.y == pytest.approx(-g * math.sin(0.2))
    # Twist: the grip still, turning at w: the centre swings about the grip.
    twist = frame.tray_twist([0, 0, 0, 0, 0, 1.0], 0.0)
    assert twist == pytest.approx(Twist(0.0, -g, 1.0))
    # A grip twist in the task frame -> speedL in the base frame.
    xd = frame.tcp_speed_command(Twist(0.1, 0.0, 0.3), z=0.3, hold_gain=2.0, hold_speed=0.02)
    assert xd == pytest.approx([0.0, 0.1, 0.0, 0.0, 0.0, 0.3], abs=1e-12)
    # Height hold is bounded.
    assert frame.tcp_speed_command(Twist(), z=0.0, hold_gain=2.0, hold_speed=0.02)[2] == pytest.approx(0.02)
    # Wrenches: TCP force in base -> task; a tray sensor turned with the tray.
    assert frame.grip_wrench([0.0, 3.0, 9.0, 0, 0, 0.5], -1.0) == pytest.approx((-3.0, 0.0, -0.5))
    assert frame.sensor_wrench([1.0, 0, 0, 0, 0, 0], 0.0, 1.0, math.pi / 2) == pytest.approx((0.0, 1.0, 0.0))


def test_tray_yaw_unwraps_across_pi():
    frame = TaskFrame(0.0, 0.2)
    frame.anchor(_tcp(0, 0, 0, math.pi - 0.05), Pose(), None)
    assert frame.tray_pose(_tcp(0, 0, 0, -math.pi + 0.05)).yaw == pytest.approx(0.1)


# ---- sensor packets ----
def test_sensor_packet_round_trip():
    data = pack_reading(1, 7, 1.25, [1, 2, 3, 4, 5, 6])
    assert unpack_reading(data) == (1, 7, 1.25, (1.0, 2.0, 3.0, 4.0, 5.0, 6.0))
    assert unpack_reading(b"junk") is None


# ---- the RTDE wire format, spoken by the emulator to a raw client ----
def _rtde_request(sock, kind, payload=b""):
    sock.sendall(wire.message(kind, payload))
    size, got = struct.unpack(">HB", sock.recv(3, socket.MSG_WAITALL))
    body = sock.recv(size - 3, socket.MSG_WAITALL) if size > 3 else b""
    return got, body


def test_emulator_speaks_rtde_to_a_raw_client():
    from proactive_hri.plant.ur.emulator import Emulator, EmulatorOptions, ports_free

    host = "127.0.0.48"
    if ports_free(host, within=PORTS_WAIT):
        pytest.skip(f"ports taken on {host}")
    em = Emulator(EmulatorOptions(host=host))
    em.start_servers()  # listening before the client connects
    thread = threading.Thread(target=em.serve, daemon=True)
    thread.start()
    try:
        sock = socket.create_connection((host, 30004), timeout=2)
        assert _rtde_request(sock, wire.REQUEST_PROTOCOL_VERSION, struct.pack(">H", 2)) == (ord("V"), b"\x01")
        kind, body = _rtde_request(sock, wire.GET_URCONTROL_VERSION)
        assert struct.unpack(">IIII", body)[:2] == (5, 11)
        kind, body = _rtde_request(sock, wire.SETUP_OUTPUTS, struct.pack(">d", 500.0) + b"timestamp,actual_TCP_pose,bogus,")
        assert body[1:] == b"DOUBLE,VECTOR6D,NOT_FOUND"
        kind, body = _rtde_request(sock, wire.SETUP_OUTPUTS, struct.pack(">d", 500.0) + b"timestamp,actual_TCP_pose,")
        assert body[1:] == b"DOUBLE,VECTOR6D"
        kind, body = _rtde_request(sock, wire.SETUP_INPUTS, b"input_int_register_0,input_double_register_3,")
        assert body == b"\x01INT32,DOUBLE"
        assert _rtde_request(sock, wire.START) == (ord("S"), b"\x01")
        size, kind = struct.unpack(">HB", sock.recv(3, socket.MSG_WAITALL))
        body = sock.recv(size - 3, socket.MSG_WAITALL)
        assert kind == wire.DATA_PACKAGE and body[0] == 1
        t, *pose = struct.unpack(">d6d", body[1:])
        assert t > 0 and pose == pytest.approx([0.6, 0.0, 0.3, 0.0, math.pi, 0.0])
        sock.close()
    finally:
        em.control({"op": "shutdown"})
        thread.join(5)


# ---- the emulator's controller model ----
def test_controller_runs_speedl_and_its_watchdog():
    c = SimController()
    c.start_program("def rtde_control():\nend")
    c.write_inputs({"input_int_register_0": 35, "input_double_register_0": 50.0})  # set_watchdog
    c.tick()
    assert c.watchdog == ("input_int_register_0", 50.0) and c.out_int[0] == 2
    c.write_inputs({"input_int_register_0": 0})
    c.tick()
    assert c.out_int[0] == 1
    regs = {f"input_double_register_{i}": v for i, v in enumerate([0.1, 0, 0, 0, 0, 0, 1.0, 0.0])}
    for _ in range(200):  # 0.4 s of speedL at 1 m/s^2, kicked every period
        c.write_inputs({"input_int_register_0": 10, **regs})
        c.tick()
    assert c.speed[0] == pytest.approx(0.1) and c.pose[0] > 0.6
    for _ in range(11):  # no writes for 22 ms > 1 / 50 Hz
        c.tick()
    assert not c.program_running and c.log[-1][1].startswith("program stopped: watchdog")
    for _ in range(20):
        c.tick()
    assert c.speed[0] == 0.0


def test_rotation_vector_round_trip():
    for r in ([0.0, math.pi, 0.0], [0.3, -0.2, 1.0], [0.0, 0.0, 0.0], [1e-7, 0, 0]):
        assert matrix_to_rotvec(rotvec_to_matrix(r)) == pytest.approx(r, abs=1e-9)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.sampled_from([0, 8, 10, 15, 31, 33, 35, 99, 255, 7, 1000, -5]),
                          st.lists(st.floats(-1e308, 1e308), min_size=8, max_size=8)), max_size=20))
def test_the_controller_model_stays_finite_and_at_rest_when_stopped_under_any_commands(commands):
    """Whatever finite registers a client writes (the RTDE port refuses non-finite ones), the
    emulated arm's pose and speed stay finite, its speed within the model's bounds, and a stop
    still brings it to rest."""
    c = SimController()
    c.start_program("def rtde_control():\nend")
    for cmd, regs in commands:
        c.write_inputs({"input_int_register_0": cmd, **{f"input_double_register_{i}": v for i, v in enumerate(regs)}})
        for _ in range(3):
            c.tick()
        values = c.output("actual_TCP_pose") + c.output("actual_TCP_speed")
        assert all(math.isfinite(v) for v in values)
        assert math.hypot(*c.speed[:3]) <= MAX_TOOL_SPEED + 1e-9
    c.trigger_emergency_stop()
    for _ in range(int(max(MAX_TOOL_SPEED, MAX_TOOL_ROTATION) / c.stop_deceleration / c.period) + 2):
        c.tick()
    assert not c.speed.any()


def test_ports_free_waits_for_a_port_being_released_and_names_one_still_taken():
    from proactive_hri.plant.ur.emulator import RTDE_PORT, ports_free

    host = "127.0.0.54"  # no other test's emulator
    held = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    held.bind((host, RTDE_PORT))
    held.listen()
    try:
        assert ports_free(host) == f"cannot bind port {RTDE_PORT} on {host} (Address already in use)"
        assert "Address already in use" in ports_free(host, within=0.3)  # still taken when the wait ends
        threading.Timer(0.2, held.close).start()  # an emulator that has just stopped, closing its sockets
        assert ports_free(host, within=PORTS_WAIT) is None
    finally:
        held.close()
