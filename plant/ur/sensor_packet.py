"""The tray's sensor stream on the wire: one UDP datagram per reading of one force-torque sensor.

The Raspberry Pi on the paper's tray reads the two RFT60 sensors at 200 Hz and sends each
reading, big-endian, as `>4sBId6d` (65 bytes): magic `PFT1`, sensor id (0 = robot side,
1 = human side), sequence number (uint32, +1 per reading of that sensor), the Pi's time stamp (s),
then fx, fy, fz (N), tx, ty, tz (N m) in the sensor's own frame. With a shared key the magic is
`PFS1` and the 65 bytes are followed by their HMAC-SHA256 under the key (97 bytes).

A datagram `PFTB` + sensor id asks the Pi to bias (zero) that sensor (the RFT60's 0x11 command);
with a key it is `PFSB` + sensor id + uint64 stamp (the host clock's microseconds, rising from one
request to the next, across trials) + the HMAC-SHA256 of those 13 bytes.
"""

from __future__ import annotations

import hashlib
import hmac
import math
import os
import stat
import struct

MAGIC = b"PFT1"
SIGNED_MAGIC = b"PFS1"
BIAS_MAGIC = b"PFTB"
SIGNED_BIAS_MAGIC = b"PFSB"
READING = struct.Struct(">4sBId6d")
MAC_SIZE = hashlib.sha256().digest_size
SIGNED_SIZE = READING.size + MAC_SIZE
BIAS = struct.Struct(">4sBQ")

# Why a datagram is not a reading (the receiver counts the rest: sender, sensor, sequence).
MALFORMED, UNSIGNED, BAD_MAC = "malformed", "unsigned", "mac"


def mac(key: bytes, body: bytes) -> bytes:
    return hmac.digest(key, body, "sha256")


def pack_reading(sensor: int, seq: int, t: float, wrench, key: bytes | None = None) -> bytes:
    """A reading as the Pi sends it; signed when `key` is given."""
    body = READING.pack(SIGNED_MAGIC if key else MAGIC, sensor, seq & 0xFFFFFFFF, t, *(float(v) for v in wrench))
    return body + mac(key, body) if key else body


def parse_reading(data: bytes, key: bytes | None, max_force: float, max_torque: float) -> tuple | str:
    """(sensor, seq, t, wrench6), or why the datagram is refused (MALFORMED, UNSIGNED, BAD_MAC).

    With a key only a signed reading with the right MAC passes; without one only an unsigned
    reading does (a signed one there means the two ends disagree about the key: refused). A time
    stamp or value that is not finite, or a force or torque past the given bounds, is malformed."""
    if key:
        if len(data) == READING.size and data.startswith(MAGIC):
            return UNSIGNED
        if len(data) != SIGNED_SIZE or not data.startswith(SIGNED_MAGIC):
            return MALFORMED
        body = data[:READING.size]
        if not hmac.compare_digest(mac(key, body), data[READING.size:]):
            return BAD_MAC
    else:
        if len(data) != READING.size or not data.startswith(MAGIC):
            return MALFORMED
        body = data
    _, sensor, seq, t, fx, fy, fz, tx, ty, tz = READING.unpack(body)
    # NaN fails every comparison, so `not (... <= bound)` refuses it with the out-of-range values
    if not (math.isfinite(t) and abs(fx) <= max_force and abs(fy) <= max_force and abs(fz) <= max_force
            and abs(tx) <= max_torque and abs(ty) <= max_torque and abs(tz) <= max_torque):
        return MALFORMED
    return sensor, seq, t, (fx, fy, fz, tx, ty, tz)


def unpack_reading(data: bytes, key: bytes | None = None) -> tuple[int, int, float, tuple] | None:
    """(sensor, seq, t, wrench6) or None for a datagram that is not a (well-signed, finite) reading."""
    reading = parse_reading(data, key, math.inf, math.inf)
    return None if isinstance(reading, str) else reading


def pack_bias_request(sensor: int, stamp: int = 0, key: bytes | None = None) -> bytes:
    """`stamp`: a number above every earlier request's, from any process (the adapter sends the
    host clock's microseconds), so that the Pi can refuse a replayed signed request."""
    if not key:
        return BIAS_MAGIC + bytes([sensor])
    body = BIAS.pack(SIGNED_BIAS_MAGIC, sensor, stamp & 0xFFFFFFFFFFFFFFFF)
    return body + mac(key, body)


MAX_KEY_FILE = 4096  # bytes
MIN_KEY = 16  # bytes (128 bits)


def read_key_file(path) -> bytes:
    """The shared key in `path`: hex digits (at least 16 bytes' worth), in a regular file only its
    owner can read. ValueError (one line, naming the file, never its content) otherwise."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)  # a FIFO must not block the open
    except OSError as exc:
        raise ValueError(f"cannot read {path} ({exc.strerror})") from None
    with os.fdopen(fd, "rb") as f:
        info = os.fstat(f.fileno())
        if not stat.S_ISREG(info.st_mode):
            raise ValueError(f"{path} is not a regular file")
        if info.st_mode & 0o077:
            raise ValueError(f"{path} can be read by others (mode {stat.S_IMODE(info.st_mode):o}): a shared key is "
                             "a secret; chmod 600 it")
        data = f.read(MAX_KEY_FILE + 1)
    text = data.decode("ascii", "replace").strip()
    if len(data) > MAX_KEY_FILE or len(text) < 2 * MIN_KEY or len(text) % 2:
        raise ValueError(f"{path} must hold the key as {2 * MIN_KEY} to {MAX_KEY_FILE} hex digits, e.g. made by: "
                         "python -c 'import secrets; print(secrets.token_hex(32))'")
    try:
        return bytes.fromhex(text)
    except ValueError:
        raise ValueError(f"{path} holds something other than hex digits") from None


def parse_bias_request(data: bytes, key: bytes | None) -> tuple[int, int] | str:
    """(sensor, stamp) of a bias request (stamp 0 unsigned), or why it is refused."""
    if key:
        if len(data) == len(BIAS_MAGIC) + 1 and data.startswith(BIAS_MAGIC):
            return UNSIGNED
        if len(data) != BIAS.size + MAC_SIZE or not data.startswith(SIGNED_BIAS_MAGIC):
            return MALFORMED
        if not hmac.compare_digest(mac(key, data[:BIAS.size]), data[BIAS.size:]):
            return BAD_MAC
        _, sensor, stamp = BIAS.unpack(data[:BIAS.size])
        return sensor, stamp
    if len(data) != len(BIAS_MAGIC) + 1 or not data.startswith(BIAS_MAGIC):
        return MALFORMED
    return data[-1], 0
