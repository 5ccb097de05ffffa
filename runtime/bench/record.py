"""`proactive bench --record`: what recording a trial costs, per 500 Hz period.

In the loop: the same trial run recorded and unrecorded, alternately; the recogniser readings
the loop skips (no HLC tick reads them) and the rows hold are filled in once its periods are over,
and timed apart. After it: writing the recording, as
`run --record` does, as MCAP and as CSV; and the same messages through the `mcap` package's own
`Writer.add_message`, which the bulk writer (runtime/recording/encode.py) stands in for.
CPU time of this thread, medians over repeats: other processes on a shared machine count less.

On the robot (`ur_record_figures`, part of `proactive ur-bench`): the UR trial run through the
real ur_rtde client against the loopback emulator, recorded and unrecorded alternately in one
run; the figure is the adapter's own Python work per 500 Hz cycle (wall time between two
`waitPeriod`s, what the robot's period has to hold), then the MCAP written after the trial.
"""

from __future__ import annotations

import math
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
from .loop_cpu import timed_ur_trial

# Each bench imports what it measures when it runs: `proactive bench` loads only the figures asked for.

TRIAL = "soft_vs_soft_diff.yaml"  # a simulated human negotiating: every channel busy
UR_TRIAL = "ur10e_kcg.yaml"  # the shipped UR trial; on the emulator a person's push (below) starts it
UR_PUSH = [6.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # N, the person's hand toward g2: grasp detected, the chart runs
UR_TRIAL_MAX = 2.0  # s per trial at most: the push brings the tray to g2 in about 2.5 s, ending the trial
# The emulator shares this machine: a stall of either process past the 20 ms watchdog or the
# sensors' 0.1 s would stop the trial it measures. Silence checks that outlast one (what the
# hardware tests use); the work per cycle they leave alone.
UR_TOLERANT = {"watchdog.min_frequency": 4.0, "checks.stale_cycles": 150, "sensor_stream.stale_after": 0.3}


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


def _write_us(recorder, path: Path, happenings=(), metadata=None) -> float:
    """CPU us per period of writing the recording to `path`, as `run --record` does."""
    start = time.thread_time()
    recorder.write(path, happenings, metadata)
    return (time.thread_time() - start) / len(recorder) * 1e6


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
            mcap_us.append(_write_us(result.recorder, path, happenings, metadata))
            csv_us.append(_write_us(result.recorder, Path(folder) / "trial.csv"))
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


def ur_record_figures(seconds: float = 10.0, pairs: int | None = None, hosts: tuple | None = None) -> dict:
    """What recording costs the adapter's 500 Hz loop on the (emulated) robot: `pairs` unrecorded
    and recorded UR trials alternately (by default as many as keep each within UR_TRIAL_MAX),
    `seconds` of them in all. Figures: medians over all their cycles of the adapter's Python work
    (wall time, as its stats keep it) and of the loop's own CPU time (`loop_cpu.LoopCpu`); the cost is
    the difference of the latter, with its range over the pairs (each pair run back to back: the
    noise a shared machine adds); then the readings filled in after the periods and the MCAP
    written after the trial, per period. Keys prefixed `ur_record_`; the emulator on the first
    free address of `hosts` (plant/ur/bench.py's BENCH_HOSTS by default)."""
    from proactive_hri.plant.ur.bench import EMULATOR_CONFIG, bench_emulator
    from proactive_hri.plant.ur.factory import hardware_path
    from proactive_hri.plant.ur.plant import UrFault

    config = load_trial_config(specs_dir() / "trials" / UR_TRIAL)
    pairs = pairs or max(1, math.ceil(seconds / (2 * UR_TRIAL_MAX)))
    config.duration = seconds / (2 * pairs)
    works, cpus = {False: [], True: []}, {False: [], True: []}
    filled, written, sizes, ends, pair_costs = [], [], [], {}, []
    with bench_emulator(hosts) as (emulator, host, overrides), tempfile.TemporaryDirectory() as folder:
        config.plant = {"kind": "ur", "hardware": str(hardware_path(EMULATOR_CONFIG)), "host": host,
                        "overrides": {**{k: v for k, v in overrides.items() if k != "robot.host"}, **UR_TOLERANT}}
        config.overrides["sensor_timeout"] = UR_TOLERANT["sensor_stream.stale_after"]  # the runtime's own age check
        path = Path(folder) / "trial.mcap"
        for _ in range(pairs):
            medians = []
            for recorded in (False, True):
                cycles, cpu, result = timed_ur_trial(
                    config, emulator, UR_PUSH, lambda loop: setattr(loop, "recorder", _Timed() if recorded else None))
                if isinstance(result, UrFault):  # (a loaded machine can starve the 20 ms watchdog) its cycles count
                    ending = f"stopped: {result.kind}"
                elif isinstance(result, BaseException):
                    raise RuntimeError(f"the UR trial failed: {result}") from result
                else:
                    ending = result.outcome
                ends[ending] = ends.get(ending, 0) + 1
                works[recorded].extend(cycles)
                cpus[recorded].extend(cpu)
                medians.append(statistics.median(cpu) if cpu else math.nan)
                if recorded and not isinstance(result, BaseException) and len(result.recorder):
                    periods = len(result.recorder)
                    filled.append(result.recorder.filled / periods * 1e6)
                    written.append(_write_us(result.recorder, path, *trial_record(result)))
                    sizes.append(path.stat().st_size / periods)
            pair_costs.append(1e6 * (medians[1] - medians[0]))  # one pair's difference, run back to back
    pair_costs = [c for c in pair_costs if math.isfinite(c)]
    if not (cpus[False] and cpus[True] and written and pair_costs):
        raise RuntimeError(f"no UR trial ran both recorded and unrecorded (endings: {ends})")
    median = statistics.median
    bare, recorded = 1e6 * median(works[False]), 1e6 * median(works[True])
    bare_cpu, recorded_cpu = 1e6 * median(cpus[False]), 1e6 * median(cpus[True])
    return {
        "ur_record_trial": UR_TRIAL,
        "ur_record_trials": 2 * pairs,
        "ur_record_trial_endings": ends,
        "ur_record_cycles_unrecorded": len(works[False]),
        "ur_record_cycles_recorded": len(works[True]),
        "ur_record_python_work_unrecorded_median_us": round(bare, 1),
        "ur_record_python_work_recorded_median_us": round(recorded, 1),
        "ur_record_python_work_difference_us": round(recorded - bare, 1),
        "ur_record_loop_cpu_unrecorded_median_us": round(bare_cpu, 2),
        "ur_record_loop_cpu_recorded_median_us": round(recorded_cpu, 2),
        "ur_record_cost_per_cycle_us": round(recorded_cpu - bare_cpu, 2),
        "ur_record_cost_per_cycle_us_pairs_min": round(min(pair_costs), 2),
        "ur_record_cost_per_cycle_us_pairs_max": round(max(pair_costs), 2),
        "ur_record_readings_filled_after_us_per_period": round(median(filled), 2),
        "ur_record_mcap_written_after_us_per_period": round(median(written), 2),
        "ur_record_mcap_bytes_per_period": round(median(sizes), 1),
    }
