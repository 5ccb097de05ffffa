"""The tray's sensor stream as the adapter receives it, with no robot and no emulator: the packet
parser against hostile bytes, and `UdpSensors` on loopback against a sender that is not the
configured source, replays, reordering and bad signatures."""

from __future__ import annotations

import logging
import math
import socket
import struct
import time

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from proactive_hri.plant.ur import sensor_packet as packet
from proactive_hri.plant.ur.forces import UdpSensors
from proactive_hri.plant.ur.sensor_packet import pack_reading, parse_reading

KEY = bytes(range(32))
MAX_F, MAX_T = 300.0, 30.0
SENSOR_IDS = {"robot": 0, "human": 1}

finite = st.floats(-MAX_T, MAX_T, allow_nan=False)
readings = st.tuples(st.sampled_from([0, 1]), st.integers(0, 2**32 - 1),
                     st.floats(0.0, 1e6, allow_nan=False), st.lists(finite, min_size=6, max_size=6))
keys = st.one_of(st.none(), st.binary(min_size=16, max_size=64))


# ---- the parser ----
@given(readings, keys)
def test_a_well_formed_reading_round_trips(reading, key):
    sensor, seq, t, wrench = reading
    assert parse_reading(pack_reading(sensor, seq, t, wrench, key), key, MAX_F, MAX_T) == (sensor, seq, t,
                                                                                         tuple(wrench))


@given(st.binary(max_size=200), keys)
def test_random_bytes_never_crash_and_pass_only_as_an_exact_reading(data, key):
    result = parse_reading(data, key, MAX_F, MAX_T)
    if not isinstance(result, str):  # accepted: then it is, byte for byte, a reading signed with this key
        assert pack_reading(*result, key) == data


@given(readings, keys, st.data())
def test_a_truncated_or_extended_reading_is_refused(reading, key, data):
    good = pack_reading(*reading, key)
    cut = data.draw(st.integers(0, len(good) - 1))
    extra = data.draw(st.binary(min_size=1, max_size=64))
    for bad in (good[:cut], good + extra):
        assert parse_reading(bad, key, MAX_F, MAX_T) == packet.MALFORMED


bad_values = st.one_of(st.just(math.nan), st.just(math.inf), st.just(-math.inf),
                       st.floats(MAX_F * (1 + 1e-9), 1e308), st.floats(-1e308, -MAX_F * (1 + 1e-9)))


@given(readings, keys, st.integers(0, 6), bad_values)
def test_a_non_finite_or_huge_value_is_refused_even_when_well_signed(reading, key, where, value):
    sensor, seq, t, wrench = reading
    if where == 6:  # the time stamp: it only has to be finite
        assume(not math.isfinite(value))
        t = value
    else:
        wrench = list(wrench)
        wrench[where] = value
    assert parse_reading(pack_reading(sensor, seq, t, wrench, key), key, MAX_F, MAX_T) == packet.MALFORMED


@given(readings, st.data())
def test_with_a_key_a_wrong_mac_or_no_mac_is_refused(reading, data):
    good = pack_reading(*reading, KEY)
    i = data.draw(st.integers(0, len(good) - 1))
    flip = data.draw(st.integers(1, 255))
    forged = good[:i] + bytes([good[i] ^ flip]) + good[i + 1:]
    assert parse_reading(forged, KEY, MAX_F, MAX_T) in (packet.BAD_MAC, packet.MALFORMED)  # a changed magic: malformed
    other = data.draw(st.binary(min_size=16, max_size=64).filter(lambda k: k != KEY))
    assert parse_reading(pack_reading(*reading, other), KEY, MAX_F, MAX_T) == packet.BAD_MAC
    assert parse_reading(pack_reading(*reading), KEY, MAX_F, MAX_T) == packet.UNSIGNED
    assert parse_reading(good, None, MAX_F, MAX_T) == packet.MALFORMED  # signed, but this end has no key


def test_the_wire_format_is_the_documented_one():
    data = pack_reading(1, 7, 1.25, [1, 2, 3, 4, 5, 6])
    assert data == b"PFT1" + struct.pack(">BId6d", 1, 7, 1.25, 1, 2, 3, 4, 5, 6) and len(data) == 65
    signed = pack_reading(1, 7, 1.25, [1, 2, 3, 4, 5, 6], KEY)
    import hashlib
    import hmac

    assert signed[:4] == b"PFS1" and signed[4:65] == data[4:]
    assert signed[65:] == hmac.new(KEY, signed[:65], hashlib.sha256).digest() and len(signed) == 97


# ---- the receiver, on loopback ----
class Stream:
    """A receiver on 127.0.0.1 and the configured source's socket, plus a forger's."""

    def __init__(self, key=None):
        self.source = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.source.bind(("127.0.0.1", 0))
        self.forger = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.forger.bind(("127.0.0.1", 0))
        self.rx = UdpSensors("127.0.0.1", 0, SENSOR_IDS, self.source.getsockname(), key, MAX_F, MAX_T)
        self.to = self.rx.sock.getsockname()

    def send(self, data: bytes, sock=None) -> None:
        (sock or self.source).sendto(data, self.to)

    def take(self, expect: int) -> int:
        """Poll until `expect` more datagrams have been seen (accepted or refused); return how many were accepted."""
        accepted, refused = 0, sum(self.rx.rejected.values())
        for _ in range(1000):  # a loopback datagram is queued by the time sendto returns; this is only a margin
            accepted += self.rx.poll()
            if accepted + sum(self.rx.rejected.values()) - refused >= expect:
                return accepted
            time.sleep(0.001)
        raise AssertionError(f"only {accepted} accepted and {self.rx.rejected} refused of {expect}")

    def close(self):
        for s in (self.source, self.forger):
            s.close()
        self.rx.close()


@pytest.fixture
def stream():
    s = Stream()
    yield s
    s.close()


def test_only_the_configured_source_is_read(stream):
    stream.send(pack_reading(1, 1, 0.0, [1, 0, 0, 0, 0, 0]))
    stream.send(pack_reading(1, 2, 0.0, [25, 0, 0, 0, 0, 0]), stream.forger)  # a 25 N push from another port
    assert stream.take(2) == 1
    assert stream.rx.latest["human"][0] == 1.0
    assert stream.rx.rejected == {"sender": 1}


def test_replayed_and_reordered_readings_are_refused(stream):
    for seq in (5, 5, 4, 6, 6, 2):
        stream.send(pack_reading(1, seq, 0.0, [seq, 0, 0, 0, 0, 0]))
    assert stream.take(6) == 2
    assert stream.rx.seq["human"] == 6 and stream.rx.latest["human"][0] == 6.0
    assert stream.rx.rejected == {"sequence": 4}
    stream.send(pack_reading(0, 3, 0.0, [3, 0, 0, 0, 0, 0]))  # each sensor keeps its own sequence
    stream.send(pack_reading(7, 9, 0.0, [0] * 6))  # no such sensor
    assert stream.take(2) == 1
    assert stream.rx.rejected == {"sequence": 4, "sensor": 1}


def test_with_a_key_only_signed_readings_count(caplog):
    s = Stream(KEY)
    try:
        with caplog.at_level(logging.WARNING, logger="proactive_hri.plant.ur.forces"):
            s.send(pack_reading(1, 1, 0.0, [9, 0, 0, 0, 0, 0]))  # unsigned
            s.send(pack_reading(1, 2, 0.0, [9, 0, 0, 0, 0, 0], b"another key of sixteen"))
            s.send(pack_reading(1, 3, 0.0, [9, 0, 0, 0, 0, 0]))
            s.send(pack_reading(1, 4, 0.0, [2, 0, 0, 0, 0, 0], KEY))
            assert s.take(4) == 1
        assert s.rx.latest["human"][0] == 2.0
        assert s.rx.rejected == {"unsigned": 2, "mac": 1}
        lines = [r.getMessage() for r in caplog.records]
        assert len(lines) == 2, lines  # once per reason
        assert all(KEY.hex() not in line for line in lines) and KEY.hex() not in repr(s.rx)
    finally:
        s.close()


def test_a_flood_costs_one_poll_a_bounded_number_of_datagrams(stream):
    for i in range(UdpSensors.MAX_PER_POLL + 20):
        stream.send(b"x" * 65, stream.forger)
    stream.rx.poll()
    assert stream.rx.rejected == {"sender": UdpSensors.MAX_PER_POLL}


def test_bias_requests_go_to_the_source_signed_and_rising():
    s = Stream(KEY)
    try:
        s.source.settimeout(5)
        stamps = []
        for _ in range(2):  # two trials' biases
            s.rx.zero(0, 1.0, request=True)
            for sensor in (0, 1):
                data, sender = s.source.recvfrom(256)
                assert sender == s.to and len(data) == packet.BIAS.size + packet.MAC_SIZE
                magic, got, stamp = packet.BIAS.unpack(data[:packet.BIAS.size])
                assert magic == b"PFSB" and got == sensor
                assert data[packet.BIAS.size:] == packet.mac(KEY, data[:packet.BIAS.size])
                stamps.append(stamp)
        assert stamps == sorted(stamps) and len(set(stamps)) == len(stamps)
    finally:
        s.close()


hostile = st.one_of(
    st.binary(max_size=300),
    st.tuples(readings, st.integers(1, 64)).map(lambda r: pack_reading(*r[0], KEY)[:-r[1]]),  # truncated
    st.tuples(readings, st.binary(min_size=1, max_size=64)).map(lambda r: pack_reading(*r[0], KEY) + r[1]),
    st.tuples(readings, bad_values).map(lambda r: pack_reading(*r[0][:3], [r[1]] * 6, KEY)),  # NaN, huge
    readings.map(lambda r: pack_reading(*r, b"not the key, but long enough")),
    readings.map(lambda r: pack_reading(*r)),  # unsigned
)


@settings(max_examples=100, deadline=None)
@given(st.lists(hostile, min_size=1, max_size=20))
def test_hostile_datagrams_from_the_source_itself_change_nothing(datagrams):
    s = Stream(KEY)
    try:
        s.send(pack_reading(1, 10, 0.0, [1, 0, 0, 0, 0, 0], KEY))
        assert s.take(1) == 1
        for data in datagrams:
            s.send(data)
        assert s.take(len(datagrams)) == 0
        assert s.rx.latest == {"human": (1.0, 0, 0, 0, 0, 0)} and s.rx.seq == {"human": 10}
        assert sum(s.rx.rejected.values()) == len(datagrams)
    finally:
        s.close()


def test_no_second_socket_can_bind_the_receivers_port(stream):
    thief = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    thief.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        with pytest.raises(OSError):
            thief.bind(stream.to)  # it would take the stream: readings for the adapter would go to it
    finally:
        thief.close()


@given(st.integers(0, 255), st.integers(0, 2**64 - 1), keys, st.binary(max_size=80))
def test_bias_requests_parse_only_as_sent(sensor, stamp, key, junk):
    data = packet.pack_bias_request(sensor, stamp, key)
    assert packet.parse_bias_request(data, key) == (sensor, stamp if key else 0)
    result = packet.parse_bias_request(junk, key)
    if not isinstance(result, str):
        assert packet.pack_bias_request(*result, key) == junk
    if key:
        assert packet.parse_bias_request(packet.pack_bias_request(sensor), key) == packet.UNSIGNED
        assert packet.parse_bias_request(data[:-1] + bytes([data[-1] ^ 1]), key) == packet.BAD_MAC
