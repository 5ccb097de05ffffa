"""`proactive bench --record`: what recording a trial costs, per 500 Hz period.

In the loop: the same trial run recorded and unrecorded, alternately; the recogniser readings
the loop skips (no HLC tick reads them) and the rows hold are filled in once its periods are over,
and timed apart. After it: writing the recording, as
`run --record` does, as MCAP and as CSV; and the same messages through the `mcap` package's own
`Writer.add_message`, which the bulk writer (runtime/recording/encode.py) stands in for.
CPU time of this thread, medians over repeats: other processes on a shared machine count less.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

from ..config import load_trial_config
from ..control.recorder import Recorder
from ..paths import specs_dir
from ..recording import CHANNELS, PERIODIC, read_recording
from ..recording.metadata import trial_record
from ..trial import build, run_trial

TRIAL = "soft_vs_soft_diff.yaml"  # a simulated human negotiating: every channel busy


class _Timed(Recorder):
    """A recorder that times the readings it fills in once the loop's periods are over."""

    filled = 0.0

    def fill_readings(self, *args) -> None:
        start = time.thread_time()
        super().fill_readings(*args)
        self.filled = time.thread_time() - start


def _loop_us(config, recorded: bool) -> tuple[float, float]:
    """(us per period in the loop's periods, us per period filling in readings after them)."""
    spec, layout, robot_goal, plant, loop = build(config)
    loop.recorder = _Timed() if recorded else None
    start = time.thread_time()
    end = loop.run(config.duration)
    spent = time.thread_time() - start
    filled = loop.recorder.filled if recorded else 0.0
    if loop.machine is not None:
        loop.machine.release()
    plant.close()
    return (spent - filled) / end.steps * 1e6, filled / end.steps * 1e6


def _stock_writer_us(path: Path, periods: int) -> float:
    """The recording's messages, already encoded, through `mcap.writer.Writer.add_message`."""
    from mcap.writer import Writer

    recording = read_recording(path)
    out = Path(path).with_suffix(".stock.mcap")
    with out.open("wb") as stream:
        start = time.thread_time()
        writer = Writer(stream)
        writer.start(profile="ros2", library="bench")
        ids = {}
        for channel in CHANNELS:
            schema = writer.register_schema(channel.schema, channel.schema_encoding, channel.schema_data())
            ids[channel.topic] = writer.register_channel(channel.topic, channel.encoding, schema)
        topics = [c.topic for c in PERIODIC]
        data = [recording.data(t) for t in topics]
        times = recording.log_times[topics[0]].tolist()
        for k, ns in enumerate(times):
            for topic, messages in zip(topics, data):
                writer.add_message(ids[topic], ns, messages[k], ns, k)
        writer.finish()
        spent = time.thread_time() - start
    out.unlink()
    return spent / periods * 1e6


def record_figures(repeat: int = 5) -> dict:
    config = load_trial_config(specs_dir() / "trials" / TRIAL)
    _loop_us(config, True)  # warm-up: imports, caches, the chart's engine class
    bare, recorded, filled = [], [], []
    for _ in range(3 * repeat):  # cheap, and the difference of two noisy figures needs more than the rest
        bare.append(_loop_us(config, False)[0])
        periods_us, fill_us = _loop_us(config, True)
        recorded.append(periods_us)
        filled.append(fill_us)
    result = run_trial(config, record=True)
    happenings, metadata = trial_record(result)
    periods = len(result.recorder)
    mcap_us, csv_us = [], []
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "trial.mcap"
        result.recorder.write(path, happenings, metadata)  # warm-up: the layout check, zstd
        for _ in range(repeat):
            start = time.thread_time()
            result.recorder.write(path, happenings, metadata)
            mcap_us.append((time.thread_time() - start) / periods * 1e6)
            start = time.thread_time()
            result.recorder.write(Path(folder) / "trial.csv")
            csv_us.append((time.thread_time() - start) / periods * 1e6)
        size = path.stat().st_size
        stock = _stock_writer_us(path, periods)
    median = statistics.median
    return {
        f"recording, trial ({TRIAL}), periods": periods,
        "recording, loop us per 500 Hz period, unrecorded": round(median(bare), 2),
        "recording, loop us per 500 Hz period, recorded": round(median(recorded), 2),
        "recording, in the loop, us added per period": round(median(recorded) - median(bare), 2),
        "recording, readings the loop skipped, filled in after it, us per period": round(median(filled), 2),
        "recording, MCAP written after the trial, us per period": round(median(mcap_us), 2),
        "recording, CSV written after the trial, us per period": round(median(csv_us), 2),
        "recording, the same messages through mcap's Writer.add_message, us per period": round(stock, 1),
        "recording, MCAP bytes per period": round(size / periods, 1),
    }
