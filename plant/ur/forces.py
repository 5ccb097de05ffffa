"""Force sources: the tray's UDP sensor stream, with its bias.

`UdpSensors` owns one non-blocking UDP socket and is drained once per control cycle (no thread:
nothing competes with the 500 Hz loop for the GIL). It keeps, per sensor, the newest reading, the
local monotonic time it arrived, and a bias (the mean of `bias_samples` readings taken at reset,
with nobody touching the tray) that is subtracted from every reading. The UR's own TCP force
needs no object: the plant reads it from RTDE with the pose (see `plant.py`).
"""

from __future__ import annotations

import logging
import math
import select
import socket
import time

from proactive_hri.config.errors import RobotStopped

from .sensor_packet import BAD_MAC, MALFORMED, UNSIGNED, pack_bias_request, parse_reading

log = logging.getLogger(__name__)

# Why a datagram was refused, as counted in `UdpSensors.rejected` and a trial's summary.
REASONS = {
    "sender": "not from sensor_stream.source",
    MALFORMED: "not a reading: wrong size or magic, a non-finite or out-of-range value",
    UNSIGNED: "unsigned, and sensor_stream.key_file is set",
    BAD_MAC: "its MAC does not match the key",
    "sensor": "an unknown sensor id",
    "sequence": "a sequence number not above the last one (a replay or out of order)",
}


class SensorTimeout(RuntimeError, RobotStopped):
    pass


class UdpSensors:
    """The newest accepted reading of each sensor. A datagram is used only if it comes from
    `source` (address and port), is a well-formed reading (signed with `key` when there is one)
    of a known sensor, and carries a sequence number above that sensor's last one: a replayed or
    reordered reading is refused. Every refusal is counted by reason (`rejected`) and logged
    once per reason; a refused datagram changes nothing."""

    MAX_PER_POLL = 64  # datagrams taken per cycle at most: a flood costs the loop a bounded time

    def __init__(self, bind: str, port: int, sensor_ids: dict[str, int], source: tuple[str, int],
                 key: bytes | None = None, max_force: float = math.inf, max_torque: float = math.inf,
                 clock=time.monotonic):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        # No SO_REUSEADDR: with it a second socket could bind the same port and take the stream
        self.sock.bind((bind, port))
        self.sock.setblocking(False)
        self._poller = select.poll()  # a poll(0) per cycle is cheaper than a BlockingIOError
        self._poller.register(self.sock, select.POLLIN)
        self.clock = clock
        self.source = (str(source[0]), int(source[1]))
        self._key = key
        self.max_force, self.max_torque = max_force, max_torque
        self.by_id = {i: name for name, i in sensor_ids.items()}
        self.ids = dict(sensor_ids)
        self.latest: dict[str, tuple] = {}
        self.arrived: dict[str, float] = {}
        self.seq: dict[str, int] = {}
        self.bias: dict[str, tuple] = {name: (0.0,) * 6 for name in sensor_ids}
        self.dropped = 0  # readings lost on the way (sequence gaps)
        self.rejected: dict[str, int] = {}  # reason -> datagrams refused

    def __repr__(self) -> str:  # never the key
        return f"UdpSensors(source={self.source}, signed={self._key is not None}, rejected={self.rejected})"

    def _refuse(self, reason: str, sender) -> None:
        count = self.rejected.get(reason, 0)
        self.rejected[reason] = count + 1
        if count == 0:
            log.warning("sensor stream: refused a datagram from %s:%s (%s); further ones are counted, not logged",
                        sender[0], sender[1], REASONS[reason])

    def poll(self) -> int:
        """Take the datagrams waiting (at most MAX_PER_POLL); return how many readings were accepted."""
        n = 0
        now = None
        for _ in range(self.MAX_PER_POLL):
            if not self._poller.poll(0):
                break
            try:
                data, sender = self.sock.recvfrom(256)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:  # e.g. an ICMP error queued on the socket: not a reading
                continue
            if sender[:2] != self.source:
                self._refuse("sender", sender)
                continue
            reading = parse_reading(data, self._key, self.max_force, self.max_torque)
            if isinstance(reading, str):
                self._refuse(reading, sender)
                continue
            sensor, seq, _t, wrench = reading
            name = self.by_id.get(sensor)
            if name is None:
                self._refuse("sensor", sender)
                continue
            last = self.seq.get(name)
            if last is not None and seq <= last:
                self._refuse("sequence", sender)
                continue
            if last is not None and seq > last + 1:
                self.dropped += seq - last - 1
            self.seq[name] = seq
            b = self.bias[name]
            self.latest[name] = tuple(w - o for w, o in zip(wrench, b))
            if now is None:
                now = self.clock()
            self.arrived[name] = now
            n += 1
        return n

    def age(self, name: str) -> float:
        """Seconds since the newest reading of `name` arrived (inf if none yet)."""
        t = self.arrived.get(name)
        return float("inf") if t is None else self.clock() - t

    def zero(self, samples: int, timeout: float, request: bool, idle=None) -> None:
        """Bias every sensor: ask the Pi to (if `request`), then average `samples` readings.
        `idle()` is called while waiting (the plant kicks the UR watchdog there)."""
        if request:
            for i in self.ids.values():
                stamp = time.time_ns() // 1000 + i  # µs of the host clock: rising across trials and processes
                try:
                    self.sock.sendto(pack_bias_request(i, stamp, self._key), self.source)
                except OSError as exc:
                    raise SensorTimeout(f"sensor stream: cannot ask {self.source[0]}:{self.source[1]} to bias "
                                        f"({exc.strerror or exc})") from None
        self.bias = {name: (0.0,) * 6 for name in self.ids}
        self.poll()  # readings queued before this call are not part of the bias
        sums = {name: [0.0] * 6 for name in self.ids}
        counts = {name: 0 for name in self.ids}
        seen = dict(self.seq)
        deadline = self.clock() + timeout
        while min(counts.values()) < samples:
            if self.clock() > deadline:
                short = {n: c for n, c in counts.items() if c < samples}
                refused = self.rejected and f"; datagrams refused: {self.rejected}"
                raise SensorTimeout(f"sensor stream: got {short} of {samples} readings in {timeout:g} s from "
                                    f"{self.source[0]}:{self.source[1]}{refused or ''}")
            self.poll()
            for name, wrench in self.latest.items():
                if self.seq.get(name) != seen.get(name):
                    seen[name] = self.seq[name]
                    if counts[name] < samples:
                        counts[name] += 1
                        sums[name] = [a + b for a, b in zip(sums[name], wrench)]
            if idle is not None:
                idle()
            time.sleep(0.001)
        self.bias = {name: tuple(v / max(samples, 1) for v in sums[name]) for name in self.ids}  # 0 samples: no bias
        self.latest = {name: tuple(w - o for w, o in zip(self.latest[name], self.bias[name])) for name in self.latest}

    def close(self) -> None:
        self.sock.close()
