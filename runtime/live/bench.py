"""What watching costs a trial: `proactive bench --live` (simulated) and part of `proactive ur-bench`.

Simulated (`live_figures`): the `soft_vs_soft_diff` trial under `--pace 0` (no pacing), run in turn
without a page (unrecorded, as `run` runs it, and recorded, as `run --record` does), with a live
view and no client, with a client that connects and never reads, and with a client that reads
every frame (another process); the real-time factor (simulated s per wall s) of each, medians over
the repeats, and each against the run without a page; and the publisher's own cost per period.

On the robot (`ur_live_figures`): the shipped UR trial on the loopback emulator through the real
ur_rtde client, recorded, without and with the publisher, and with a client reading the stream; the
adapter's Python work per 500 Hz cycle (wall time between two `waitPeriod`s, what the robot's period
must hold, any wait for the interpreter's lock included), medians and p99 over every cycle.
"""

from __future__ import annotations

import math
import socket
import statistics
import subprocess
import sys
import time

from ..bench.loop_cpu import timed_ur_trial
from ..config import load_trial_config
from ..control.recorder import COLUMNS
from ..paths import specs_dir
from .frames import Publisher
from .server import LiveView

# Each bench imports what it measures when it runs: `proactive bench` loads only the figures asked for.

TRIAL = "soft_vs_soft_diff.yaml"
READER = ("import socket, sys\n"
          "s = socket.create_connection(('127.0.0.1', int(sys.argv[1])))\n"
          "s.sendall(b'GET /events HTTP/1.1\\r\\nHost: 127.0.0.1\\r\\n\\r\\n')\n"
          "while s.recv(65536):\n    pass\n")


def _reader(port: int) -> subprocess.Popen:
    """A client in its own process that reads the stream as fast as it comes (as a browser does)."""
    return subprocess.Popen([sys.executable, "-c", READER, str(port)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _stalled(port: int) -> socket.socket:
    """A client that asks for the stream and never reads it."""
    s = socket.socket()
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 2048)
    s.connect(("127.0.0.1", port))
    s.sendall(b"GET /events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
    return s


def _streams(view: LiveView, n: int, timeout: float = 10.0) -> None:
    deadline = time.monotonic() + timeout
    while sum(c.open for c in view.clients) < n and time.monotonic() < deadline:
        time.sleep(0.01)


def _timed(config, **kw) -> tuple[float, float, object]:
    """(wall s, this thread's CPU s, result) of one trial."""
    from ..trial import run_trial

    wall, cpu = time.perf_counter(), time.thread_time()
    result = run_trial(config, **kw)
    return time.perf_counter() - wall, time.thread_time() - cpu, result


class _Loop:
    machine = None


def publisher_us(calls: int = 100_000) -> float:
    """CPU us of one publisher's call (the loop makes one every `every` periods), on a trial's row."""
    pub, loop = Publisher(500.0), _Loop()
    row = (0.0,) * (len(COLUMNS) - 2) + (-1, 0)
    start = time.thread_time()
    for _ in range(calls):
        pub(row, loop)
    return (time.thread_time() - start) / calls * 1e6


def live_figures(repeat: int = 5) -> dict:
    config = load_trial_config(specs_dir() / "trials" / TRIAL)
    _timed(config)  # warm-up: imports, the chart's engine class
    modes = ("unrecorded", "recorded", "live, no client", "live, a client that never reads", "live, a client reading")
    walls, cpus = {m: [] for m in modes}, {m: [] for m in modes}
    simulated = periods = None
    with LiveView() as view:
        for _ in range(repeat):
            for mode in modes:
                extra, reader = {}, None
                if mode.startswith("live"):
                    extra["observer"] = view.attach(config, pace=0.0)
                    if "never" in mode:
                        reader = _stalled(view.port)
                    elif "reading" in mode:
                        reader = _reader(view.port)
                    _streams(view, 0 if reader is None else 1)
                wall, cpu, result = _timed(config, record=mode == "recorded", **extra)
                if "observer" in extra:
                    extra["observer"].finish(result.summary())
                if isinstance(reader, socket.socket):
                    reader.close()
                elif reader is not None:
                    view.wait_for_pages(2.0)
                    reader.kill()
                    reader.wait()
                simulated, periods = result.end.t, result.end.steps
                walls[mode].append(wall)
                cpus[mode].append(cpu)
    median = statistics.median
    figures = {"live trial": TRIAL, "live trial, periods": periods, "live repeats": repeat}
    for m in modes:
        figures[f"live real-time factor, {m}"] = round(simulated / median(walls[m]), 1)
    for m in modes[1:]:  # each run against the unrecorded run just before it: a loaded machine's drift cancels
        ratios = [base / wall for base, wall in zip(walls["unrecorded"], walls[m])]
        figures[f"live real-time factor, {m}, against unrecorded (median of pairs)"] = round(median(ratios), 3)
    for m in modes:
        figures[f"live loop CPU us per period, {m}"] = round(median(cpus[m]) / periods * 1e6, 2)
    call = publisher_us()
    figures["live publisher's call, us"] = round(call, 3)
    figures["live publisher, us per period"] = round(call / Publisher(500.0).every, 3)
    return figures


# ---- on the robot ----
class _TimedObserver:
    """The publisher, each call timed on the wall clock in the loop's thread: a wait for the
    interpreter's lock while a server thread holds it counts, as it costs the loop."""

    def __init__(self, publisher: Publisher):
        self.publisher, self.every, self.calls = publisher, publisher.every, []

    def __call__(self, row, loop) -> None:
        start = time.perf_counter_ns()
        self.publisher(row, loop)
        self.calls.append(time.perf_counter_ns() - start)


def _watched(observer):
    """The loop as `run --live` without --record runs it: no recorder, `observer` (or none) watching."""
    def prepare(loop):
        loop.recorder = None
        loop.observer, loop.observe_every = observer, getattr(observer, "every", 1)

    return prepare


def _q(values, p: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(p * len(ordered)))]


def ur_live_figures(seconds: float = 10.0, hosts: tuple | None = None) -> dict:
    """What publishing costs the adapter's 500 Hz loop: UR trials as `run --live` runs them (the
    publisher called on every HLC tick, unrecorded) in rounds of three -- no publisher, the publisher
    with no page, the publisher with a client reading the stream -- `seconds` of them in all. The
    figures: the publisher's calls timed in the loop (wall, per cycle: their sum over the cycles),
    the loop's own CPU per cycle and the adapter's Python work per cycle in each mode. Keys
    prefixed `ur_live_`."""
    from proactive_hri.plant.ur.bench import EMULATOR_CONFIG, bench_emulator
    from proactive_hri.plant.ur.factory import hardware_path
    from proactive_hri.plant.ur.plant import UrFault

    from ..bench.record import UR_PUSH, UR_TOLERANT, UR_TRIAL, UR_TRIAL_MAX

    config = load_trial_config(specs_dir() / "trials" / UR_TRIAL)
    rounds = max(1, math.ceil(seconds / (3 * UR_TRIAL_MAX)))
    config.duration = seconds / (3 * rounds)
    modes = ("none", "no client", "client")  # no publisher; the publisher, no page; the publisher, a client reading
    works, cpus, calls, cycles = ({m: [] for m in modes} for _ in range(4))
    ends: dict = {}
    sent = published = 0
    with bench_emulator(hosts) as (emulator, host, overrides), LiveView() as view:
        config.plant = {"kind": "ur", "hardware": str(hardware_path(EMULATOR_CONFIG)), "host": host,
                        "overrides": {**{k: v for k, v in overrides.items() if k != "robot.host"}, **UR_TOLERANT}}
        config.overrides["sensor_timeout"] = UR_TOLERANT["sensor_stream.stale_after"]
        for _ in range(rounds):
            for mode in modes:
                observer = reader = None
                if mode != "none":
                    observer = _TimedObserver(view.attach(config, robot=True))
                    if mode == "client":
                        reader = _reader(view.port)
                        _streams(view, 1)
                work, cpu, result = timed_ur_trial(config, emulator, UR_PUSH, _watched(observer))
                if isinstance(result, UrFault):  # (a loaded machine can starve the watchdog) its cycles count
                    ending = f"stopped: {result.kind}"
                elif isinstance(result, BaseException):
                    raise RuntimeError(f"the UR trial failed: {result}") from result
                else:
                    ending = str(result.outcome)
                ends[ending] = ends.get(ending, 0) + 1
                if observer is not None:
                    observer.publisher.finish({"outcome": ending})
                    calls[mode].extend(observer.calls)
                    cycles[mode].append(observer.publisher.periods)
                if reader is not None:
                    view.wait_for_pages(2.0)
                    sent, published = sent + view.clients[-1].sent, published + observer.publisher.seq
                    reader.kill()
                    reader.wait()
                works[mode].extend(work)
                cpus[mode].extend(cpu)
    if not all(works[m] and cpus[m] for m in modes) or not all(calls[m] for m in modes[1:]):
        raise RuntimeError(f"no UR trial ran in every mode (endings: {ends})")
    median = statistics.median
    figures = {"ur_live_trial": UR_TRIAL, "ur_live_trials": 3 * rounds, "ur_live_trial_endings": ends}
    for m in modes[1:]:
        key = m.replace(" ", "_")
        figures[f"ur_live_publish_per_cycle_{key}_us"] = round(sum(calls[m]) / 1e3 / sum(cycles[m]), 3)
        figures[f"ur_live_publisher_call_{key}_median_us"] = round(median(calls[m]) / 1e3, 2)
        figures[f"ur_live_publisher_call_{key}_p99_us"] = round(_q(calls[m], 0.99) / 1e3, 2)
        figures[f"ur_live_publisher_call_{key}_max_us"] = round(max(calls[m]) / 1e3, 1)
    for m in modes:
        key = {"none": "no_publisher"}.get(m, m.replace(" ", "_"))
        figures[f"ur_live_loop_cpu_{key}_median_us"] = round(1e6 * median(cpus[m]), 2)
        figures[f"ur_live_python_work_{key}_median_us"] = round(1e6 * median(works[m]), 1)
        figures[f"ur_live_python_work_{key}_p99_us"] = round(1e6 * _q(works[m], 0.99), 1)
    figures["ur_live_frames_sent_of_published"] = f"{sent} of {published}"
    return figures
