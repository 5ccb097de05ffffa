"""A recording read back: its channels, metadata, happenings and the per-period series.

A file that is not a whole MCAP recording -- cut short, damaged, another program's -- is a
`RecordingError` whose message is one line naming the file and what is wrong.
"""

from __future__ import annotations

import io
import json
import math
import os
import stat
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from proactive_hri.config.errors import InputError

from .channels import PERIODIC, SPARSE, column_unit
from .encode import DOUBLES_AT, HEAD, N_DOUBLES, yaw_of


class RecordingError(InputError):
    """A recording that cannot be read; the message is one line."""


@dataclass
class Recording:
    path: Path
    channels: dict[str, tuple[str, str]]  # topic -> (schema name, message encoding)
    counts: dict[str, int]  # topic -> messages
    metadata: dict[str, dict[str, str]]
    log_times: dict[str, np.ndarray]  # topic -> ns
    _data: dict[str, list[bytes]] = field(repr=False, default_factory=dict)

    def data(self, topic: str) -> list[bytes]:
        """The encoded messages of a channel, in time order."""
        return self._data[topic]

    def messages(self, topic: str) -> list[dict]:
        """The JSON objects of a JSON channel, in time order."""
        return [json.loads(d) for d in self._data[topic]]

    def table(self) -> dict[str, list | np.ndarray]:
        """One row per period, flat and unit-named (`t_s`, `x_m`, ..., `intent`, `score_g1`, ...,
        `state`), for pandas, polars or a CSV."""
        try:
            return self._table()
        except (KeyError, TypeError, ValueError, IndexError) as exc:  # messages of another shape than ours
            raise RecordingError(f"{self.path}: not a proactive recording (a message without what its channel "
                                 f"holds: {type(exc).__name__} {exc})") from None

    def _table(self) -> dict[str, list | np.ndarray]:
        missing = [c.topic for c in PERIODIC + SPARSE if c.topic not in self.channels]
        if missing:
            raise RecordingError(f"{self.path}: not a proactive recording (no channel {missing[0]})")
        n = self.counts[PERIODIC[0].topic]
        for c in PERIODIC:
            if self.counts[c.topic] != n:
                raise RecordingError(f"{self.path}: {c.topic} has {self.counts[c.topic]} messages, "
                                     f"{PERIODIC[0].topic} {n}: not one message per period")
        ns = self.log_times[PERIODIC[0].topic]
        out: dict = {"t_s": ns / 1e9}
        for j, c in enumerate(PERIODIC):
            if c.encoding == "cdr":
                values = self._doubles(c.topic, N_DOUBLES[c.schema], n)
                if c.schema.endswith("PoseStamped"):
                    columns = [values[:, 0], values[:, 1], yaw_of(values[:, 5], values[:, 6])]
                else:
                    columns = [values[:, 0], values[:, 1], values[:, 5]]
                for name, col in zip(c.columns, columns):
                    out[f"{name}_{column_unit(name)}"] = col
                if c.stamp is not None and (j + 1 == len(PERIODIC) or PERIODIC[j + 1].stamp != c.stamp):
                    out[f"{c.stamp}_s"] = self._stamps(c.topic, n)  # after the last channel it stamps
            elif c.topic == "/intent":
                objs = self.messages(c.topic)
                out["intent"] = [o["intent"] for o in objs]
                goals = max((len(o["scores"]) for o in objs if o["scores"]), default=0)
                for g in range(goals):
                    out[f"score_g{g + 1}"] = np.array(
                        [math.nan if not o["scores"] or o["scores"][g] is None else o["scores"][g] for o in objs])
            else:
                objs = self.messages(c.topic)
                for key, name in zip(c.fields, c.columns):
                    out[f"{name}_{column_unit(name)}"] = np.array(
                        [math.nan if o[key] is None else o[key] for o in objs], dtype=float)
        changes = list(zip(self.log_times["/hlc/state"].tolist(), (o["state"] for o in self.messages("/hlc/state"))))
        states, i, current = [], 0, None
        for t in ns.tolist():
            while i < len(changes) and changes[i][0] <= t:
                current = changes[i][1]
                i += 1
            states.append(current)
        out["state"] = states
        return out

    def planar(self, topic: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One periodic ROS 2 channel of ours decoded alone: (log times in s, values (periods, 3) in
        its columns' order, header stamps in s). A replay reads only the channels it feeds."""
        c = next((c for c in PERIODIC if c.topic == topic and c.encoding == "cdr"), None)
        if c is None:
            raise KeyError(topic)
        n = self.counts.get(topic, 0)
        if topic not in self.channels:
            raise RecordingError(f"{self.path}: no channel {topic} ({c.doc})")
        values = self._doubles(topic, N_DOUBLES[c.schema], n)
        if c.schema.endswith("PoseStamped"):
            planar = np.stack([values[:, 0], values[:, 1], yaw_of(values[:, 5], values[:, 6])], axis=1)
        else:
            planar = values[:, [0, 1, 5]]
        return self.log_times[topic] / 1e9, planar, self._stamps(topic, n) if n else np.zeros(0)

    def _stamps(self, topic: str, n: int) -> np.ndarray:
        """The header stamps of a stamped channel, in s."""
        raw = np.frombuffer(b"".join(self._data[topic]), np.uint8).reshape(n, -1)
        sec = raw[:, 4:8].copy().view("<i4").reshape(n).astype(np.int64)
        nsec = raw[:, 8:12].copy().view("<u4").reshape(n).astype(np.int64)
        return (sec * 1_000_000_000 + nsec) / 1e9

    def _doubles(self, topic: str, count: int, n: int) -> np.ndarray:
        data = self._data[topic]
        size = DOUBLES_AT - HEAD + 8 * count
        if any(len(d) != size for d in data):
            raise RecordingError(f"{self.path}: {topic}'s messages are not the stamped messages proactive writes")
        raw = np.frombuffer(b"".join(data), np.uint8).reshape(n, size)
        return raw[:, DOUBLES_AT - HEAD:].copy().view("<f8").reshape(n, count)


def _read_regular(path: Path) -> bytes:
    """The whole file, if it is a regular one. Opened without blocking, then the open file checked:
    a FIFO would block the open and the read forever, a device never ends."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as exc:
        raise RecordingError(f"{path}: cannot read it: {exc.strerror}") from None
    with os.fdopen(fd, "rb") as f:
        mode = os.fstat(f.fileno()).st_mode
        if not stat.S_ISREG(mode):
            what = "a folder" if stat.S_ISDIR(mode) else "not a regular file (a pipe, device or socket)"
            raise RecordingError(f"{path}: is {what}; only a regular file is read as a recording")
        os.set_blocking(f.fileno(), True)
        try:
            return f.read()
        except OSError as exc:
            raise RecordingError(f"{path}: cannot read it: {exc.strerror}") from None


def read_recording(path: str | Path) -> Recording:
    """Every record of the file, read in order with every CRC checked (each chunk's, the data
    section's, the summary's), the message counts checked against the file's statistics."""
    from mcap.records import Channel, DataEnd, Footer, Message, Metadata, Schema, Statistics
    from mcap.stream_reader import StreamReader  # mcap only when a file is read

    path = Path(path)
    raw = _read_regular(path)
    schemas, channels, metadata = {}, {}, {}
    data: dict[int, list[bytes]] = {}
    times: dict[int, list[int]] = {}
    statistics = footer = data_end = None
    try:
        for record in StreamReader(io.BytesIO(raw), validate_crcs=True, record_size_limit=len(raw)).records:
            if isinstance(record, Message):
                data[record.channel_id].append(record.data)
                times[record.channel_id].append(record.log_time)
            elif isinstance(record, Channel):
                channels[record.id] = record
                data.setdefault(record.id, [])
                times.setdefault(record.id, [])
            elif isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Metadata):
                metadata[record.name] = dict(record.metadata)
            elif isinstance(record, Statistics):
                statistics = record
            elif isinstance(record, DataEnd):
                data_end = record
            elif isinstance(record, Footer):
                footer = record
    except Exception as exc:  # noqa: BLE001 - a damaged file fails in the reader's own ways; say which, in one line
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise RecordingError(f"{path}: not a whole MCAP recording ({reason})") from None
    if footer is None or data_end is None or statistics is None:
        raise RecordingError(f"{path}: not a whole MCAP recording (no summary: cut short?)")
    summary_end = len(raw) - 8 - 4  # the summary's CRC covers it through the footer's fields before the CRC
    if footer.summary_crc and zlib.crc32(raw[footer.summary_start:summary_end]) != footer.summary_crc:
        raise RecordingError(f"{path}: not a whole MCAP recording (the summary's CRC does not match)")
    by_topic = {}
    for cid, channel in channels.items():
        schema = schemas.get(channel.schema_id)
        by_topic[channel.topic] = cid
        expected = statistics.channel_message_counts.get(cid, 0)
        if len(data[cid]) != expected:
            raise RecordingError(f"{path}: not a whole MCAP recording ({channel.topic} holds {len(data[cid])} "
                                 f"messages, its statistics {expected})")
    return Recording(
        path,
        {c.topic: (schemas[c.schema_id].name if c.schema_id in schemas else "", c.message_encoding)
         for c in channels.values()},
        {topic: len(data[cid]) for topic, cid in by_topic.items()},
        metadata,
        {topic: np.array(times[cid], np.int64) for topic, cid in by_topic.items()},
        {topic: data[cid] for topic, cid in by_topic.items()},
    )
