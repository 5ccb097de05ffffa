"""Message records of a whole recording built in bulk: numpy fills each field of every period at once.

A chunk holds `CHUNK_PERIODS` periods. Within a chunk every period's messages (one per periodic
channel, in `PERIODIC` order) take the same bytes: the CDR messages are fixed-size, and each JSON
message is padded with spaces (JSON's own whitespace) to its channel's longest in the chunk. So a
chunk is one (periods, bytes) array and each message's offset is arithmetic. The CDR layout is
checked once per process against mcap-ros2-support's own encoder (`check_layout`).
"""

from __future__ import annotations

import io
import json
import struct
from itertools import chain, repeat

import numpy as np

from .channels import FRAME, PERIODIC, ROS2_DEFINITIONS, Channel

CHUNK_PERIODS = 1000  # 2 s at 500 Hz: about 1 MB before compression
MESSAGE = 0x05  # the MCAP Message record's opcode
HEAD = 31  # opcode (1), record length (8), channel id (2), sequence (4), log time (8), publish time (8)
_FRAME = FRAME.encode() + b"\0"
BODY = 4 + 8 + 4 + len(_FRAME)  # CDR: encapsulation, stamp (sec, nanosec), frame_id (length, text)
DOUBLES_AT = HEAD + 4 + -(-(BODY - 4) // 8) * 8  # the first float64, 8-aligned from the CDR body's start
N_DOUBLES = {"geometry_msgs/msg/WrenchStamped": 6, "geometry_msgs/msg/TwistStamped": 6,
             "geometry_msgs/msg/PoseStamped": 7}


def cdr_size(channel: Channel) -> int:
    return DOUBLES_AT + 8 * N_DOUBLES[channel.schema]


def yaw_of(z, w) -> np.ndarray:
    """The yaw of a quaternion about z, as the reader computes it (the writer checks it gives the yaw back)."""
    return 2 * np.arctan2(np.ascontiguousarray(z, dtype=float), np.ascontiguousarray(w, dtype=float))


# Steps, in units in the last place of (z, w), tried in turn on a quaternion whose yaw does not read back.
_NUDGES = [(dz, dw) for reach in (1, 2, 3) for dz in range(-reach, reach + 1) for dw in range(-reach, reach + 1)
           if max(abs(dz), abs(dw)) == reach]


def _step(x: np.ndarray, ulps: int) -> np.ndarray:
    for _ in range(abs(ulps)):
        x = np.nextafter(x, np.inf if ulps > 0 else -np.inf)
    return x


def yaw_quaternion(yaw) -> tuple[np.ndarray, np.ndarray]:
    """(z, w) of the yaw about z, chosen among the floats a few ulps from (sin, cos) of yaw/2 so that
    `yaw_of` reads the very yaw back (sin and cos alone miss it by an ulp one time in ten): a replay
    feeds the loop the tray's yaw bit for bit. Still a unit quaternion to within 1e-15."""
    yaw = np.asarray(yaw, dtype=float)
    z, w = np.sin(yaw / 2), np.cos(yaw / 2)
    off = np.flatnonzero(yaw_of(z, w) != yaw)
    for dz, dw in _NUDGES:
        if not len(off):
            break
        zz, ww = _step(z[off], dz), _step(w[off], dw)
        hit = yaw_of(zz, ww) == yaw[off]
        z[off[hit]], w[off[hit]] = zz[hit], ww[hit]
        off = off[~hit]
    return z, w  # a non-finite yaw stays as sin and cos make it


def _doubles(channel: Channel, cols: list[np.ndarray]) -> list[np.ndarray]:
    """A planar quantity as its 3D message's float64s, in the message's order."""
    a, b, c = cols
    zero = np.zeros_like(a)
    if channel.schema == "geometry_msgs/msg/PoseStamped":  # position; the yaw as a quaternion about z
        return [a, b, zero, zero, zero, *yaw_quaternion(c)]
    return [a, b, zero, zero, zero, c]  # (force, torque) or (linear, angular)


def _put(block: np.ndarray, at: int, values: np.ndarray, dtype: str) -> None:
    """`values` (one per row) as little-endian `dtype` into every row of `block` at byte `at`."""
    raw = np.ascontiguousarray(values, dtype=dtype).view(np.uint8).reshape(len(block), -1)
    block[:, at:at + raw.shape[1]] = raw


def _texts(values: np.ndarray) -> list[str]:
    """Each float as JSON: Python's shortest repr (a list's repr makes them all in C), made once
    per run of equal values (F_ref holds between HLC ticks, the scores between readings), null
    where not finite (JSON has no NaN or infinity)."""
    n = len(values)
    if n == 0:
        return []
    bits = values.view(np.int64)  # equal bits: -0.0 stays apart from 0.0
    starts = np.flatnonzero(np.concatenate([[True], bits[1:] != bits[:-1]]))
    texts = repr(values[starts].tolist())[1:-1].split(", ")
    for i in np.flatnonzero(~np.isfinite(values[starts])).tolist():
        texts[i] = "null"
    if len(starts) == n:
        return texts
    runs = np.diff(np.append(starts, n)).tolist()
    return list(chain.from_iterable(map(repeat, texts, runs)))


def _stamp_ns(seconds: np.ndarray) -> np.ndarray:
    """Seconds as a stamp's ns (not finite or before 0: 0)."""
    s = np.where(np.isfinite(seconds), seconds, 0.0)
    return np.clip(np.rint(s * 1e9), 0, 2**31 * 1e9 - 1).astype(np.int64)


def json_texts(channel: Channel, cols: list) -> list[str]:
    """One JSON text per period: one format per message, of texts made column by column."""
    if channel.topic == "/intent":
        intent, scores = cols
        goals = int(intent.max(initial=-1)) + 1 if scores is None else scores.shape[1]
        names = list(map(["none", *(f"g{g + 1}" for g in range(goals))].__getitem__, (intent + 1).tolist()))
        if scores is None:
            return [f'{{"intent":"{n}","scores":null}}' for n in names]
        template = '{"intent":"%s","scores":[' + ",".join(["%s"] * goals) + "]}"
        texts = list(map(template.__mod__, zip(names, *(_texts(scores[:, g]) for g in range(goals)))))
        for i in np.flatnonzero(np.isnan(scores).any(axis=1)).tolist():  # no reading yet
            texts[i] = f'{{"intent":"{names[i]}","scores":null}}'
        return texts
    template = "{" + ",".join(f'"{key}":%s' for key in channel.fields) + "}"
    return list(map(template.__mod__, zip(*(_texts(col) for col in cols))))


def periodic_chunk(columns: dict, ns: np.ndarray, seq: np.ndarray, channel_ids: dict[str, int],
                   channels: tuple[Channel, ...] = PERIODIC):
    """The records of the periods given (`columns` sliced to them): (bytes, {channel id: (log
    times, offsets)})."""
    n = len(ns)
    texts = {c.topic: json_texts(c, [columns.get(name) for name in c.columns])
             for c in channels if c.encoding == "json"}
    sizes = [cdr_size(c) if c.encoding == "cdr" else HEAD + max(map(len, texts[c.topic])) for c in channels]
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(int).tolist()
    width = int(sum(sizes))
    # What every period has in common, laid once: opcodes, lengths, channel ids, the CDR headers.
    template = bytearray(width)
    for c, at, size in zip(channels, starts, sizes):
        template[at:at + 11] = struct.pack("<BQH", MESSAGE, size - 9, channel_ids[c.topic])
        if c.encoding == "cdr":
            template[at + HEAD:at + HEAD + 16 + len(_FRAME)] = (
                b"\0\1\0\0" + bytes(8) + struct.pack("<I", len(_FRAME)) + _FRAME)
    block = np.empty((n, width), np.uint8)
    block[:] = np.frombuffer(bytes(template), np.uint8)
    stamp = np.empty((n, 20), np.uint8)  # sequence, log time, publish time: one period's, every message's
    _put(stamp, 0, seq, "<u4")
    _put(stamp, 4, ns, "<u8")
    stamp[:, 12:20] = stamp[:, 4:12]
    sec_nsec = np.empty((n, 8), np.uint8)
    _put(sec_nsec, 0, ns // 1_000_000_000, "<i4")
    _put(sec_nsec, 4, ns % 1_000_000_000, "<u4")
    index = {}
    for c, at, size in zip(channels, starts, sizes):
        block[:, at + 11:at + HEAD] = stamp
        if c.encoding == "cdr":
            if c.stamp is None:
                block[:, at + HEAD + 4:at + HEAD + 12] = sec_nsec
            else:
                own = _stamp_ns(columns[c.stamp])
                _put(block, at + HEAD + 4, own // 1_000_000_000, "<i4")
                _put(block, at + HEAD + 8, own % 1_000_000_000, "<u4")
            doubles = _doubles(c, [columns[name] for name in c.columns])
            _put(block, at + DOUBLES_AT, np.stack(doubles, axis=1), "<f8")
        else:
            w = size - HEAD
            padded = "".join(map(str.ljust, texts[c.topic], [w] * n)).encode()
            block[:, at + HEAD:at + size] = np.frombuffer(padded, np.uint8).reshape(n, w)
        index[channel_ids[c.topic]] = (ns, np.arange(n, dtype=np.int64) * width + at)
    return block.tobytes(), index


def sparse_chunk(messages: list[tuple[int, int, dict]], sequences: dict[int, int]):
    """Records of the happenings (log time ns, channel id, JSON object), in time order."""
    parts, index, at = [], {}, 0
    for ns, cid, obj in sorted(messages, key=lambda m: m[0]):
        data = json.dumps(obj, separators=(",", ":"), allow_nan=False).encode()
        seq = sequences.get(cid, 0)
        sequences[cid] = seq + 1
        record = struct.pack("<BQHIQQ", MESSAGE, 22 + len(data), cid, seq, ns, ns) + data
        times, offsets = index.setdefault(cid, ([], []))
        times.append(ns)
        offsets.append(at)
        parts.append(record)
        at += len(record)
    return b"".join(parts), {cid: (np.array(t, np.int64), np.array(o, np.int64)) for cid, (t, o) in index.items()}


_CHECKED = False


def check_layout() -> None:
    """The hand-laid CDR of each ROS 2 channel, byte for byte as mcap-ros2-support encodes the same
    message (once per process): a mismatch is a fault here, never a file Foxglove misreads."""
    global _CHECKED
    if _CHECKED:
        return
    from mcap.reader import make_reader  # the writer's libraries, only when the check runs
    from mcap_ros2.writer import Writer

    for c in PERIODIC:
        if c.encoding != "cdr":
            continue
        values = [np.array([v]) for v in (0.25, -1.5, 0.75)]
        columns = dict(zip(c.columns, values))
        if c.stamp is not None:
            columns[c.stamp] = np.array([3.002])  # its own stamp, here the period's
        ns = np.array([3_002_000_000], np.int64)
        records, _ = periodic_chunk(columns, ns, np.zeros(1, np.int64), {c.topic: 1}, (c,))
        ours = records[HEAD:cdr_size(c)]
        d = [float(x[0]) for x in _doubles(c, values)]
        vec = lambda x, y, z: {"x": x, "y": y, "z": z}  # noqa: E731
        header = {"stamp": {"sec": 3, "nanosec": 2_000_000}, "frame_id": FRAME}
        if c.schema.endswith("WrenchStamped"):
            msg = {"header": header, "wrench": {"force": vec(*d[0:3]), "torque": vec(*d[3:6])}}
        elif c.schema.endswith("TwistStamped"):
            msg = {"header": header, "twist": {"linear": vec(*d[0:3]), "angular": vec(*d[3:6])}}
        else:
            msg = {"header": header, "pose": {"position": vec(*d[0:3]), "orientation": {
                "x": d[3], "y": d[4], "z": d[5], "w": d[6]}}}
        buffer = io.BytesIO()
        writer = Writer(buffer)
        writer.write_message(c.topic, writer.register_msgdef(c.schema, ROS2_DEFINITIONS[c.schema]), msg, log_time=0)
        writer.finish()
        buffer.seek(0)
        (_, _, theirs), = make_reader(buffer).iter_messages()
        if theirs.data != ours:
            raise AssertionError(f"the CDR laid out for {c.schema} differs from mcap-ros2-support's")
    _CHECKED = True
