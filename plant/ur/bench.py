"""The adapter's timing against the loopback emulator: what `proactive ur-bench` prints.

A 500 Hz admittance loop (M a + B v = F on the robot-side force) through the real ur_rtde
client and the `UrPlant`, the emulator in its own process streaming both tray sensors. Figures:
the loop period's median and p99, the Python work per cycle (read + command + the loop's own
arithmetic, i.e. everything between two `waitPeriod`s) and missed cycles per minute (a period
longer than checks.overrun_factor x 2 ms).

`--link-drop N` (`run_link_drop_bench`): the emulator SIGKILLed mid-trial N times, each client in
its own process; figures: from the emulator's death to the adapter's stop (the fault raised, the
stop path done) and to the client process's exit, median and worst, and how each run ended.
"""

from __future__ import annotations

import socket
import statistics
import time
from contextlib import contextmanager

from ..protocol import Pose, Twist
from .beeps import Beeper
from .config import load_hardware_config
from .emulator import EmulatorOptions, EmulatorProcess, ports_free
from .factory import hardware_path

# Each bench imports what it measures when it runs: `proactive bench` loads only the figures asked for.

EMULATOR_CONFIG = "specs/hardware/ur10e_emulator.yaml"
MIN_SECONDS, MAX_SECONDS = 0.1, 3600.0  # a bench run's length: a few cycles at least, an hour at most
MAX_RUNS = 1000  # link-drop runs (about 2 s each)
BENCH_HOSTS = ("127.0.0.45", "127.0.0.46", "127.0.0.47")


def _quantile(values, q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def _free_udp_port() -> int:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def run_ur_bench(seconds: float = 10.0, mass: float = 10.0, damping: float = 50.0, stiffness: float = 10.0) -> dict:
    """Start an emulator, run the loop for `seconds`, return the figures (keys prefixed `ur_`)."""
    from .plant import UrPlant

    host = next((h for h in BENCH_HOSTS if ports_free(h) is None), None)
    if host is None:
        raise RuntimeError(f"no free loopback address for the UR emulator among {', '.join(BENCH_HOSTS)}")
    sensor_port = _free_udp_port()
    options = EmulatorOptions(host=host, sensor_target=("127.0.0.1", sensor_port))
    config = load_hardware_config(hardware_path(EMULATOR_CONFIG),
                                  {"robot.host": host, "sensor_stream.port": sensor_port,
                                   "sensor_stream.source.host": host})
    dt = config.period
    with EmulatorProcess(options) as emulator:
        with UrPlant(config, beeper=Beeper(enabled=False)) as plant:
            plant.reset(Pose())
            emulator.control.request("set_sensor", sensor=0, wrench=[-2.0, 0, 0, 0, 0, 0])
            v = x = 0.0
            cycles = int(round(seconds / dt))
            started = time.perf_counter()
            for _ in range(cycles):
                sample = plant.read()
                # An admittance with a spring to the start: the steady 2 N push holds the arm 0.2 m out, however
                # long the bench runs (without it the arm crossed the workspace's edge after about 18 s).
                v = (mass * v + dt * (sample.robot_wrench.fx - stiffness * x)) / (mass + dt * damping)
                x += v * dt
                plant.command(Twist(v, 0.0, 0.0))
                plant.step(dt)
            elapsed = time.perf_counter() - started
            stats = plant.stats
            periods, works = list(stats.periods), list(stats.works)
            emulator_overruns = emulator.control.state()["overruns"]
    return {
        "ur_cycles": stats.cycles,
        "ur_seconds": round(elapsed, 2),
        "ur_loop_period_median_ms": round(1e3 * statistics.median(periods), 3),
        "ur_loop_period_p99_ms": round(1e3 * _quantile(periods, 0.99), 3),
        "ur_loop_period_max_ms": round(1e3 * max(periods), 3),
        "ur_python_work_median_us": round(1e6 * statistics.median(works), 1),
        "ur_python_work_p99_us": round(1e6 * _quantile(works, 0.99), 1),
        "ur_missed_cycles_per_min": round(stats.missed / (elapsed / 60.0), 1),
        "ur_emulator_overruns": emulator_overruns,
    }


@contextmanager
def bench_emulator(hosts: tuple | None = None):
    """An emulator on the first free address of `hosts` (default BENCH_HOSTS), streaming both tray
    sensors to a free local port: yields (emulator, its host, the hardware overrides that point the
    emulator's config at it)."""
    hosts = hosts or BENCH_HOSTS
    host = next((h for h in hosts if ports_free(h) is None), None)
    if host is None:
        raise RuntimeError(f"no free loopback address for the UR emulator among {', '.join(hosts)}")
    sensor_port = _free_udp_port()
    with EmulatorProcess(EmulatorOptions(host=host, sensor_target=("127.0.0.1", sensor_port))) as emulator:
        yield emulator, host, {"robot.host": host, "sensor_stream.port": sensor_port,
                               "sensor_stream.source.host": host}


# ---- link drop: the emulator killed mid-trial ----
LINK_DROP_CLIENT = "proactive_hri.plant.ur.bench"  # `python -m proactive_hri.plant.ur.bench CLIENT-JSON`: one client run (below)


def _link_drop_client(spec: dict) -> int:
    """One client run: drive the arm, SIGKILL the emulator at cycle `kill_cycle`, run on until the
    adapter stops; write the monotonic times (one clock for every process) as JSON to `spec["out"]`."""
    import json
    import os
    import signal

    from .plant import UrFault, UrPlant

    config = load_hardware_config(hardware_path(EMULATOR_CONFIG),
                                  {"robot.host": spec["host"], "sensor_stream.port": spec["sensor_port"],
                                   "sensor_stream.source.host": spec["host"]})
    out = {"fault": None}
    plant = UrPlant(config, beeper=Beeper(enabled=False))
    try:
        plant.reset(Pose())
        k = 0
        while True:
            plant.read()
            plant.command(Twist(0.05, 0.0, 0.0))
            if k == spec["kill_cycle"]:
                time.sleep(spec["kill_delay"])  # spreads the kill over the cycle's phases
                out["killed"] = time.monotonic()
                os.kill(spec["emulator_pid"], signal.SIGKILL)
            plant.step(config.period)
            k += 1
    except UrFault as fault:
        out["fault"], out["fault_at"] = fault.kind, time.monotonic()
    finally:
        plant.close()
        out["closed"] = time.monotonic()
        out["stop"] = getattr(plant, "stop_record", None)
        with open(spec["out"], "w") as f:
            json.dump(out, f)
    return 0


def run_link_drop_bench(runs: int = 20) -> dict:
    """Kill the emulator mid-trial `runs` times: how long from its death to the adapter's stop,
    to the end of close(), and to the client process's exit (ms), and how each run ended."""
    import json
    import random
    import subprocess
    import sys
    import tempfile
    from pathlib import Path

    host = next((h for h in BENCH_HOSTS if ports_free(h) is None), None)
    if host is None:
        raise RuntimeError(f"no free loopback address for the UR emulator among {', '.join(BENCH_HOSTS)}")
    fault_ms, exit_ms, endings = [], [], {}
    rng = random.Random(1)
    with tempfile.TemporaryDirectory(prefix="proactive-link-drop-") as scratch:  # gone afterwards
        result_file = Path(scratch) / "run.json"
        for _ in range(runs):
            result_file.unlink(missing_ok=True)
            sensor_port = _free_udp_port()
            options = EmulatorOptions(host=host, sensor_target=("127.0.0.1", sensor_port))
            with EmulatorProcess(options) as emulator:
                spec = {"host": host, "sensor_port": sensor_port, "emulator_pid": emulator.process.pid,
                        "kill_cycle": rng.randrange(100, 300), "kill_delay": rng.uniform(0.0, 0.002),
                        "out": str(result_file)}
                client = subprocess.Popen([sys.executable, "-m", LINK_DROP_CLIENT, json.dumps(spec)],
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                try:
                    client.wait(timeout=30)
                except subprocess.TimeoutExpired:  # a client stuck inside ur_rtde
                    client.kill()
                    client.wait()
                exited = time.monotonic()
            result = json.loads(result_file.read_text()) if result_file.exists() else {}
            if not result:
                ending = f"exit {client.returncode}" + (" (segfault)" if client.returncode == -11 else "")
            elif "killed" not in result:
                ending = f"fault {result['fault']} before the kill"
            else:
                ending = f"fault {result['fault']}" if result.get("fault") else "no fault"
            endings[ending] = endings.get(ending, 0) + 1
            if "killed" in result:
                if result.get("fault_at"):
                    fault_ms.append(1e3 * (result["fault_at"] - result["killed"]))
                exit_ms.append(1e3 * (exited - result["killed"]))
    figures = {"ur_link_drop_runs": runs, "ur_link_drop_endings": endings}
    for name, values in (("stop", fault_ms), ("exit", exit_ms)):
        if values:
            figures[f"ur_link_drop_to_{name}_median_ms"] = round(statistics.median(values), 1)
            figures[f"ur_link_drop_to_{name}_max_ms"] = round(max(values), 1)
            figures[f"ur_link_drop_to_{name}_n"] = len(values)
    return figures


if __name__ == "__main__":
    import json
    import sys

    sys.exit(_link_drop_client(json.loads(sys.argv[1])))
