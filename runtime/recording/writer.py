"""A trial's recording written as one MCAP file: every channel of `channels.py`, then metadata.

The file is written beside its name and renamed into place when whole, so a reader never meets a
half-written recording under the name asked for. A symlink's file is the one written (the link
stays); a device (/dev/null, /dev/full) is written straight into, never renamed onto.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..files import replace_file
from ..version import version
from .channels import CHANNELS, PERIODIC
from .encode import CHUNK_PERIODS, check_layout, periodic_chunk, sparse_chunk
from .mcap_file import McapFile


def nanoseconds(t) -> np.ndarray:
    """Seconds on the loop's clock as MCAP log times (ns; before 0 is 0)."""
    return np.maximum(np.rint(np.asarray(t, dtype=float) * 1e9), 0).astype(np.int64)


def write_recording(path: str | Path, columns: dict, sparse: list[tuple[float, str, dict]],
                    metadata: dict[str, dict[str, str]]) -> Path:
    """`columns`: name -> one value per period (`t` in s; `intent` goal indices, -1 idle; `scores`
    an array (periods, goals), NaN before the first reading, or None); `sparse`: (t in s, topic,
    JSON object) of each happening; `metadata`: record name -> string map."""
    check_layout()
    path = Path(path)
    missing = [name for c in PERIODIC for name in (*c.columns, *([c.stamp] if c.stamp else []))
               if name not in columns and name != "scores"]
    if missing:
        raise ValueError(f"the recording lacks the columns {', '.join(missing)}")
    ns = nanoseconds(columns["t"])
    n = len(ns)

    def write(out) -> None:
        mcap = McapFile(out, f"proactive {version()}")
        mcap.start()
        ids = {}
        for channel in CHANNELS:
            schema = mcap.add_schema(channel.schema, channel.schema_encoding, channel.schema_data())
            ids[channel.topic] = mcap.add_channel(channel.topic, channel.encoding, schema)
        for name, data in metadata.items():
            mcap.add_metadata(name, data)
        seq = np.arange(n, dtype=np.int64)
        for a in range(0, n, CHUNK_PERIODS):
            b = min(a + CHUNK_PERIODS, n)
            piece = {k: (None if v is None else v[a:b]) for k, v in columns.items()}
            mcap.add_chunk(*periodic_chunk(piece, ns[a:b], seq[a:b], ids))
        happenings = [(int(nanoseconds(t)), ids[topic], obj) for t, topic, obj in sparse]
        mcap.add_chunk(*sparse_chunk(happenings, {}))
        mcap.finish()

    replace_file(path, write)  # a disk that refuses part of it leaves no torn recording
    return path
