"""Message records of a whole recording built in bulk: numpy fills each field of every period at once.

A chunk holds `CHUNK_PERIODS` periods. Within a chunk every period's messages (one per periodic
channel, in `PERIODIC` order) take the same bytes: the CDR messages are fixed-size, and each JSON
message is padded with spaces (JSON's own whitespace) to its channel's longest in the chunk. So a
chunk is one (periods, bytes) array and each message's offset is arithmetic. The CDR layout is
checked once per process against mcap-ros2-support's own encoder (`check_layout`).
"""

from __future__ import annotations

import json
import math
import struct

import numpy as np

from .channels import FRAME, PERIODIC, Channel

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


def _doubles(channel: Channel, cols: list[np.ndarray]) -> list[np.ndarray]:
    """A planar quantity as its 3D message's float64s, in the message's order."""
    a, b, c = cols
    zero = np.zeros_like(a)
    if channel.schema == "geometry_msgs/msg/PoseStamped":  # position; the yaw as a quaternion about z
        return [a, b, zero, zero, zero, np.sin(c / 2), np.cos(c / 2)]
    return [a, b, zero, zero, zero, c]  # (force, torque) or (linear, angular)


def _put(block: np.ndarray, at: int, values: np.ndarray, dtype: str) -> None:
    """`values` (one per row) as little-endian `dtype` into every row of `block` at byte `at`."""
    raw = np.ascontiguousarray(values, dtype=dtype).view(np.uint8).reshape(len(block), -1)
    block[:, at:at + raw.shape[1]] = raw


def _head(block: np.ndarray, at: int, length: int | np.ndarray, channel_id: int, seq: np.ndarray,
          ns: np.ndarray) -> None:
    block[:, at] = MESSAGE
    _put(block, at + 1, np.broadcast_to(np.asarray(length, "<u8"), seq.shape), "<u8")
    _put(block, at + 9, np.full(len(seq), channel_id), "<u2")
    _put(block, at + 11, seq, "<u4")
    _put(block, at + 15, ns, "<u8")
    _put(block, at + 23, ns, "<u8")


def _number(v: float) -> str:
    return repr(v) if math.isfinite(v) else "null"


def json_texts(channel: Channel, cols: list[np.ndarray]) -> list[str]:
    """One JSON text per period."""
    if channel.topic == "/intent":
        intent, scores = cols
        names = ["none" if i < 0 else f"g{i + 1}" for i in intent.tolist()]
        if scores is None:
            return [f'{{"intent":"{n}","scores":null}}' for n in names]
        out = []
        for n, row in zip(names, scores.tolist()):
            if row[0] != row[0]:  # NaN: no reading yet
                out.append(f'{{"intent":"{n}","scores":null}}')
            else:
                out.append(f'{{"intent":"{n}","scores":[{",".join(map(_number, row))}]}}')
        return out
    keys = list(channel.fields)
    template = "{" + ",".join(f'"{k}":%r' for k in keys) + "}"
    stacked = np.stack(cols, axis=1)
    texts = list(map(template.__mod__, map(tuple, stacked.tolist())))
    bad = ~np.isfinite(stacked).all(axis=1)
    for i in np.flatnonzero(bad).tolist():  # JSON has no NaN or infinity: null
        texts[i] = "{" + ",".join(f'"{k}":{_number(v)}' for k, v in zip(keys, stacked[i].tolist())) + "}"
    return texts


def periodic_chunk(columns: dict, ns: np.ndarray, seq: np.ndarray, channel_ids: dict[str, int],
                   channels: tuple[Channel, ...] = PERIODIC):
    """The records of the periods given (`columns` sliced to them): (bytes, {channel id: (log
    times, offsets)})."""
    n = len(ns)
    texts = {c.topic: json_texts(c, [columns.get(name) for name in c.columns])
             for c in channels if c.encoding == "json"}
    sizes = []
    for c in channels:
        if c.encoding == "cdr":
            sizes.append(cdr_size(c))
        else:
            sizes.append(HEAD + max(map(len, texts[c.topic])))
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(int)
    width = int(sum(sizes))
    block = np.zeros((n, width), np.uint8)
    sec, nsec = ns // 1_000_000_000, ns % 1_000_000_000
    index = {}
    for c, at, size in zip(channels, starts.tolist(), sizes):
        cid = channel_ids[c.topic]
        _head(block, at, size - 9, cid, seq, ns)
        if c.encoding == "cdr":
            block[:, at + HEAD + 1] = 1  # CDR little-endian
            _put(block, at + HEAD + 4, sec, "<i4")
            _put(block, at + HEAD + 8, nsec, "<u4")
            _put(block, at + HEAD + 12, np.full(n, len(_FRAME)), "<u4")
            block[:, at + HEAD + 16:at + HEAD + 16 + len(_FRAME)] = np.frombuffer(_FRAME, np.uint8)
            doubles = _doubles(c, [columns[name] for name in c.columns])
            _put(block, at + DOUBLES_AT, np.stack(doubles, axis=1), "<f8")
        else:
            w = size - HEAD
            padded = "".join(text.ljust(w) for text in texts[c.topic]).encode()
            block[:, at + HEAD:at + size] = np.frombuffer(padded, np.uint8).reshape(n, w)
        index[cid] = (ns, np.arange(n, dtype=np.int64) * width + at)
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
    from mcap_ros2._dynamic import serialize_dynamic

    from .channels import ROS2_DEFINITIONS

    for c in PERIODIC:
        if c.encoding != "cdr":
            continue
        values = [np.array([v]) for v in (0.25, -1.5, 0.75)]
        columns = dict(zip(c.columns, values))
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
        theirs = serialize_dynamic(c.schema, ROS2_DEFINITIONS[c.schema])[c.schema](msg)
        if bytes(theirs) != ours:
            raise AssertionError(f"the CDR laid out for {c.schema} differs from mcap-ros2-support's")
    _CHECKED = True
