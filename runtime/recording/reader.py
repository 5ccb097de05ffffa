"""A recording read back: its channels, metadata, happenings and the per-period series.

A file that is not a whole MCAP recording -- cut short, damaged, another program's -- is a
`RecordingError` whose message is one line naming the file and what is wrong.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .channels import PERIODIC, SPARSE, column_unit
from .encode import DOUBLES_AT, HEAD, N_DOUBLES


class RecordingError(Exception):
    """A recording that cannot be read; the message is one line."""


@dataclass
class Recording:
    path: Path
    channels: dict[str, tuple[str, str]]  # topic -> (schema name, message encoding)
    counts: dict[str, int]  # topic -> messages
    metadata: dict[str, dict[str, str]]
    log_times: dict[str, np.ndarray]  # topic -> ns
    _data: dict[str, list[bytes]] = field(repr=False, default_factory=dict)

    def messages(self, topic: str) -> list[dict]:
        """The JSON objects of a JSON channel, in time order."""
        return [json.loads(d) for d in self._data[topic]]

    def table(self) -> dict[str, list | np.ndarray]:
        """One row per period, flat and unit-named (`t_s`, `x_m`, ..., `intent`, `score_g1`, ...,
        `state`), for pandas, polars or a CSV."""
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
        for c in PERIODIC:
            if c.encoding == "cdr":
                values = self._doubles(c.topic, N_DOUBLES[c.schema], n)
                if c.schema.endswith("PoseStamped"):
                    columns = [values[:, 0], values[:, 1], 2 * np.arctan2(values[:, 5], values[:, 6])]
                else:
                    columns = [values[:, 0], values[:, 1], values[:, 5]]
                for name, col in zip(c.columns, columns):
                    out[f"{name}_{column_unit(name)}"] = col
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

    def _doubles(self, topic: str, count: int, n: int) -> np.ndarray:
        data = self._data[topic]
        size = DOUBLES_AT - HEAD + 8 * count
        if any(len(d) != size for d in data):
            raise RecordingError(f"{self.path}: {topic}'s messages are not the stamped messages proactive writes")
        raw = np.frombuffer(b"".join(data), np.uint8).reshape(n, size)
        return raw[:, DOUBLES_AT - HEAD:].copy().view("<f8").reshape(n, count)


def read_recording(path: str | Path) -> Recording:
    from mcap.reader import make_reader

    path = Path(path)
    try:
        stream = path.open("rb")
    except OSError as exc:
        raise RecordingError(f"{path}: cannot read it: {exc.strerror}") from None
    with stream:
        try:
            reader = make_reader(stream, validate_crcs=True)
            summary = reader.get_summary()
            if summary is None:
                raise RecordingError(f"{path}: not a whole MCAP recording (no summary: cut short?)")
            channels = {c.topic: (summary.schemas[c.schema_id].name if c.schema_id else "", c.message_encoding)
                        for c in summary.channels.values()}
            data: dict[str, list[bytes]] = {topic: [] for topic in channels}
            times: dict[str, list[int]] = {topic: [] for topic in channels}
            for _, channel, message in reader.iter_messages(log_time_order=True):
                data[channel.topic].append(message.data)
                times[channel.topic].append(message.log_time)
            metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        except RecordingError:
            raise
        except Exception as exc:  # noqa: BLE001 - a damaged file fails in the reader's own ways; say which, in one line
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise RecordingError(f"{path}: not a whole MCAP recording ({reason})") from None
    counts = {topic: len(d) for topic, d in data.items()}
    if summary.statistics is not None:
        for cid, expected in summary.statistics.channel_message_counts.items():
            topic = summary.channels[cid].topic
            if counts.get(topic) != expected:
                raise RecordingError(f"{path}: not a whole MCAP recording ({topic} holds {counts.get(topic)} "
                                     f"messages, its index {expected})")
    return Recording(path, channels, counts, metadata,
                     {topic: np.array(t, np.int64) for topic, t in times.items()}, data)
