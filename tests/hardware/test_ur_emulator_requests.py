"""The emulator against hostile requests on every port it serves: generated control requests, random
and malformed RTDE bytes, an endless dashboard line, megabytes of non-script on the script port.
It stays alive, answers the next good request, prints one line per refusal and never a traceback,
and never streams to an address outside loopback.

Its own emulator process (on `HOST` + 5, beside the conftest's), its stderr kept in a file.
"""

from __future__ import annotations

import ipaddress
import json
import math
import socket
import struct

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from proactive_hri.plant.ur import rtde_wire as wire
from proactive_hri.plant.ur.emulator import (CONTROL_PORT, DASHBOARD_PORT, MAX_LINE, MAX_SCRIPT, OPS, RTDE_PORT,
                                             SCRIPT_PORT, EmulatorOptions, EmulatorProcess, ports_free)

from .conftest import HOST, PORTS_WAIT, free_udp_port

pytestmark = pytest.mark.hardware

EM_HOST = str(ipaddress.ip_address(HOST) + 5)


@pytest.fixture(scope="module")
def hostile(tmp_path_factory):
    problem = ports_free(EM_HOST, within=PORTS_WAIT)
    if problem:
        pytest.skip(f"UR emulator ports unavailable on {EM_HOST}: {problem}")
    log = tmp_path_factory.mktemp("emulator") / "stderr.txt"
    with open(log, "wb") as stderr:
        em = EmulatorProcess(EmulatorOptions(host=EM_HOST, sensor_target=("127.0.0.1", free_udp_port())),
                             stderr=stderr).start()
        em.log = log
        try:
            yield em
        finally:
            em.stop()
    assert "Traceback" not in log.read_text(errors="replace")


def _alive(em) -> dict:
    """The emulator still runs and answers a good request."""
    assert em.process.poll() is None, em.log.read_text(errors="replace")[-2000:]
    return em.control.state()


def _raw_control(em, line: bytes) -> dict:
    with socket.create_connection((EM_HOST, CONTROL_PORT), timeout=5) as sock:
        sock.sendall(line)
        reply = sock.makefile("rb").readline()
    return json.loads(reply)


json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-2**70, 2**70) | st.floats() | st.text(max_size=20),
    lambda inner: st.lists(inner, max_size=8) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=20)
addresses = st.sampled_from(["127.0.0.1", "127.9.9.9", "192.168.1.10", "10.0.0.1", "8.8.8.8", "0.0.0.0",
                             "255.255.255.255", "localhost", "example.com", "::1", ""])
targets = st.one_of(json_values, st.lists(st.one_of(addresses, json_values), min_size=2, max_size=2),
                    st.tuples(addresses, st.one_of(st.integers(-5, 70_000), st.text(max_size=6))).map(list))
ops = st.sampled_from(sorted(set(OPS) - {"shutdown", "drop_link"}) + ["bogus", ""])  # those two end the test
requests = st.fixed_dictionaries({"op": ops}, optional={
    "sensor": st.one_of(st.integers(-3, 3), json_values), "wrench": st.one_of(json_values, st.lists(
        st.floats(), min_size=0, max_size=8)), "target": targets, "seconds": json_values,
    "pose": json_values, "extra": json_values})


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                   HealthCheck.too_slow])
@given(requests)
def test_generated_control_requests_are_answered_and_never_reach_past_loopback(hostile, request):
    hostile.control.file.write((json.dumps(request) + "\n").encode())  # NaN and Infinity as Python writes them
    reply = json.loads(hostile.control.file.readline())
    assert isinstance(reply.get("ok"), bool) and (reply["ok"] or reply.get("error"))
    state = _alive(hostile)
    target = state["sensor_target"]
    assert target is None or ipaddress.ip_address(target[0]).is_loopback, target
    if request["op"] == "sensor_stream" and reply["ok"]:  # back to the module's own loopback target
        hostile.control.request("sensor_stream", target=["127.0.0.1", free_udp_port()])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=300))
def test_control_lines_that_are_not_json_are_refused(hostile, junk):
    reply = _raw_control(hostile, junk.replace(b"\n", b" ") + b"\n")
    assert reply["ok"] is False or junk.strip().startswith(b"{")
    _alive(hostile)


def test_the_audits_requests_are_refused_and_the_emulator_lives(hostile):
    for request, words in [
        ({"op": "sensor_stream", "target": ["192.168.1.10", 5005]}, "not a loopback address"),
        ({"op": "set_sensor", "sensor": 1, "wrench": [1, 2, 3]}, "list of 6 numbers"),
        ({"op": "sensor_stream", "target": ["127.0.0.1", "5005"]}, "target must be"),
    ]:
        with pytest.raises(RuntimeError, match=words):
            hostile.control.request(**request)
        _alive(hostile)
    assert _alive(hostile)["refused"]["control"] >= 3


def test_an_endless_control_line_is_refused(hostile):
    reply = _raw_control(hostile, b"x" * MAX_LINE)  # exactly: bytes left unread would reset the connection
    assert reply["ok"] is False and "longer than" in reply["error"]
    _alive(hostile)


def _rtde(sock, kind, payload=b""):
    sock.sendall(wire.message(kind, payload))
    head = sock.recv(3, socket.MSG_WAITALL)
    size, got = struct.unpack(">HB", head)
    return got, sock.recv(size - 3, socket.MSG_WAITALL) if size > 3 else b""


def _good_rtde_session():
    with socket.create_connection((EM_HOST, RTDE_PORT), timeout=5) as sock:
        assert _rtde(sock, wire.REQUEST_PROTOCOL_VERSION, struct.pack(">H", 2)) == (ord("V"), b"\x01")


def _closed(sock) -> bool:
    """The peer closed the connection (whatever it sent first)."""
    sock.settimeout(5)
    try:
        while sock.recv(65536):
            pass
    except ConnectionResetError:
        pass
    return True


rtde_kinds = st.sampled_from([ord(c) for c in "VvOISPUM"] + [0, 255])


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.one_of(st.binary(min_size=1, max_size=400),
                 st.tuples(rtde_kinds, st.binary(max_size=64)).map(lambda m: wire.message(*m)),
                 st.tuples(st.integers(0, 2), rtde_kinds).map(lambda m: struct.pack(">HB", *m))))
def test_random_and_malformed_rtde_bytes_never_crash_it(hostile, data):
    with socket.create_connection((EM_HOST, RTDE_PORT), timeout=5) as sock:
        sock.sendall(data)
        sock.shutdown(socket.SHUT_WR)  # a message cut short: the emulator sees its end
        assert _closed(sock)
    _good_rtde_session()
    _alive(hostile)


@pytest.mark.parametrize("kind, payload", [
    (wire.REQUEST_PROTOCOL_VERSION, b""),  # each of these raised inside the handler before
    (wire.SETUP_OUTPUTS, b"\x00\x01"),
    (wire.SETUP_OUTPUTS, struct.pack(">d", math.nan) + b"timestamp"),
    (wire.SETUP_OUTPUTS, struct.pack(">d", math.inf) + b"timestamp"),
    (wire.DATA_PACKAGE, b""),
    (wire.DATA_PACKAGE, b"\x07" + b"\x00" * 8),
    (wire.SETUP_INPUTS, b"x," * 20_000),  # its reply would not fit one message
])
def test_each_malformed_rtde_message_drops_only_its_connection(hostile, kind, payload):
    before = _alive(hostile)["refused"].get("rtde", 0)
    with socket.create_connection((EM_HOST, RTDE_PORT), timeout=5) as sock:
        sock.sendall(wire.message(kind, payload))
        assert _closed(sock)
    assert _alive(hostile)["refused"]["rtde"] == before + 1
    _good_rtde_session()


def test_a_non_finite_input_register_is_refused(hostile):
    with socket.create_connection((EM_HOST, RTDE_PORT), timeout=5) as sock:
        kind, body = _rtde(sock, wire.SETUP_INPUTS, b"input_double_register_0,")
        assert body == b"\x01DOUBLE"
        sock.sendall(wire.message(wire.DATA_PACKAGE, b"\x01" + struct.pack(">d", math.nan)))
        assert _closed(sock)
    _alive(hostile)


def test_megabytes_of_non_script_are_cut_off(hostile):
    with socket.create_connection((EM_HOST, SCRIPT_PORT), timeout=10) as sock:
        try:
            for _ in range(64):  # up to 64 MiB; the emulator hangs up after the first bytes
                sock.sendall(b"\x00garbage" * (1 << 17))
        except (BrokenPipeError, ConnectionResetError):
            pass
        assert _closed(sock)
    _alive(hostile)


def test_a_script_that_never_ends_is_cut_off_at_its_bound(hostile):
    with socket.create_connection((EM_HOST, SCRIPT_PORT), timeout=10) as sock:
        try:
            sock.sendall(b"def forever():\n" + b"  sleep(1)\n" * (MAX_SCRIPT // 10 + 100))
        except (BrokenPipeError, ConnectionResetError):
            pass
        assert _closed(sock)
    assert _alive(hostile)["refused"]["script"] >= 1


def test_an_endless_dashboard_line_is_refused(hostile):
    with socket.create_connection((EM_HOST, DASHBOARD_PORT), timeout=10) as sock:
        f = sock.makefile("rwb", buffering=0)
        assert f.readline().startswith(b"Connected")
        try:
            f.write(b"p" * MAX_LINE)
        except (BrokenPipeError, ConnectionResetError):
            pass
        assert b"too long" in f.readline()
    with socket.create_connection((EM_HOST, DASHBOARD_PORT), timeout=10) as sock:
        f = sock.makefile("rwb", buffering=0)
        f.readline()
        f.write(b"get robot model\n")
        assert f.readline().strip() == b"UR10"
    _alive(hostile)


def test_every_refusal_is_one_line_on_stderr(hostile):
    """Each refusal line names its port; there is no traceback (the fixture checks that again at the end)."""
    with pytest.raises(RuntimeError):
        hostile.control.request("bogus")
    _alive(hostile)  # the line is written before the reply
    text = hostile.log.read_text(errors="replace")
    lines = [line for line in text.splitlines() if line.strip()]
    assert lines and all(line.startswith("ur-emulator: refused a ") for line in lines), lines[:5]
