"""An MCAP file written from message records built elsewhere, in bulk.

The `mcap` package's `Writer.add_message` builds a Python record object per message, far more
than a recording of eleven messages a 500 Hz period can afford (`proactive bench --record`). So the records inside a chunk are built in bulk (numpy,
`encode.py`) and handed over here as bytes with their offsets; this module frames them as the
MCAP specification says, with the `mcap` package's own record classes for everything else
(header, schemas, channels, metadata, chunk and message indexes, statistics, summary, footer).
The result is an ordinary indexed, chunked, zstd-compressed MCAP file; the `mcap` reader reads it.
"""

from __future__ import annotations

import struct
import zlib
from typing import BinaryIO

import numpy as np
import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (Channel, Chunk, ChunkIndex, DataEnd, Footer, Header, Metadata, MetadataIndex, Schema,
                          Statistics, SummaryOffset)
from mcap.writer import MCAP0_MAGIC

_ZSTD = zstandard.ZstdCompressor(level=1)  # faster than the default level 3, and as small on these records
PROFILE = "ros2"  # the CDR channels are ROS 2 messages; Foxglove and ROS 2 tools read them as a bag's


class McapFile:
    """Write order: `start`, `add_schema`/`add_channel`, `add_metadata`, `add_chunk` ..., `finish`."""

    def __init__(self, stream: BinaryIO, library: str):
        self._out = stream
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._counts: dict[int, int] = {}
        self._start = self._end = None
        self._messages = 0
        self._library = library
        self._crc = 0  # of the data section, as DataEnd records it: a reader can tell a damaged byte anywhere in it

    def _emit(self, data: bytes) -> None:
        self._crc = zlib.crc32(data, self._crc)
        self._out.write(data)

    def _write(self, builder: RecordBuilder) -> int:
        """Write what `builder` holds; the offset it starts at."""
        offset = self._out.tell()
        self._emit(builder.end())
        return offset

    def start(self) -> None:
        self._emit(MCAP0_MAGIC)
        builder = RecordBuilder()
        Header(PROFILE, self._library).write(builder)
        self._write(builder)

    def add_schema(self, name: str, encoding: str, data: bytes) -> int:
        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas.append(schema)
        builder = RecordBuilder()
        schema.write(builder)
        self._write(builder)
        return schema.id

    def add_channel(self, topic: str, message_encoding: str, schema_id: int) -> int:
        channel = Channel(id=len(self._channels) + 1, topic=topic, message_encoding=message_encoding,
                          schema_id=schema_id, metadata={})
        self._channels.append(channel)
        self._counts[channel.id] = 0
        builder = RecordBuilder()
        channel.write(builder)
        self._write(builder)
        return channel.id

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        builder = RecordBuilder()
        Metadata(name=name, metadata=data).write(builder)
        length = builder.count
        offset = self._write(builder)
        self._metadata_indexes.append(MetadataIndex(offset=offset, length=length, name=name))

    def add_chunk(self, records: bytes, index: dict[int, tuple[np.ndarray, np.ndarray]]) -> None:
        """`records`: Message records back to back; `index`: channel id -> (log times in ns, offsets
        of its messages in `records`), each in the order written."""
        times = [t for t, _ in index.values() if len(t)]
        if not times:
            return
        start, end = min(int(t.min()) for t in times), max(int(t.max()) for t in times)
        compressed = _ZSTD.compress(records)
        builder = RecordBuilder()
        Chunk(compression="zstd", data=compressed, message_start_time=start, message_end_time=end,
              uncompressed_crc=zlib.crc32(records), uncompressed_size=len(records)).write(builder)
        chunk_length = builder.count
        chunk_offset = self._write(builder)
        offsets, parts, at = {}, [], chunk_offset + chunk_length
        for channel_id, (t, where) in index.items():
            if not len(t):
                continue
            pairs = np.empty((len(t), 2), "<u8")
            pairs[:, 0], pairs[:, 1] = t, where
            # MessageIndex: channel id (u16), then (log time, offset) pairs with their byte length (u32).
            body = struct.pack("<HI", channel_id, pairs.nbytes) + pairs.tobytes()
            parts.append(struct.pack("<BQ", Opcode.MESSAGE_INDEX, len(body)) + body)
            offsets[channel_id] = at
            at += len(parts[-1])
            self._counts[channel_id] += len(t)
            self._messages += len(t)
        self._emit(b"".join(parts))
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=start, message_end_time=end, chunk_start_offset=chunk_offset,
            chunk_length=chunk_length, message_index_offsets=offsets, message_index_length=at - chunk_offset - chunk_length,
            compression="zstd", compressed_size=len(compressed), uncompressed_size=len(records)))
        self._start = start if self._start is None else min(self._start, start)
        self._end = end if self._end is None else max(self._end, end)

    def finish(self) -> None:
        builder = RecordBuilder()
        DataEnd(self._crc).write(builder)
        self._out.write(builder.end())
        summary_start = self._out.tell()
        summary = RecordBuilder()
        offsets = []

        def group(opcode, records) -> None:
            begin = summary.count
            for record in records:
                record.write(summary)
            if summary.count > begin:
                offsets.append(SummaryOffset(opcode, summary_start + begin, summary.count - begin))

        group(Opcode.SCHEMA, self._schemas)
        group(Opcode.CHANNEL, self._channels)
        group(Opcode.STATISTICS, [Statistics(
            attachment_count=0, channel_count=len(self._channels), channel_message_counts=dict(self._counts),
            chunk_count=len(self._chunk_indexes), message_count=self._messages,
            message_end_time=self._end or 0, message_start_time=self._start or 0,
            metadata_count=len(self._metadata_indexes), schema_count=len(self._schemas))])
        group(Opcode.CHUNK_INDEX, self._chunk_indexes)
        group(Opcode.METADATA_INDEX, self._metadata_indexes)
        summary_offset_start = summary_start + summary.count
        for offset in offsets:
            offset.write(summary)
        data = summary.end()
        crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 20, summary_start, summary_offset_start),
                         zlib.crc32(data))
        self._out.write(data)
        builder = RecordBuilder()
        Footer(summary_start=summary_start, summary_offset_start=summary_offset_start, summary_crc=crc).write(builder)
        self._out.write(builder.end())
        self._out.write(MCAP0_MAGIC)
