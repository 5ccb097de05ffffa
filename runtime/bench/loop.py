"""`proactive bench`: how fast the closed loop runs. Medians over repeats; machines are noisy."""

from __future__ import annotations

import json
import statistics
import time

from ..config import load_trial_config
from ..paths import specs_dir
from ..trial import build
from .hlc import hlc_figures, start_figures
from .intent import recognizer_us


def _kcg_config():
    return load_trial_config(specs_dir() / "trials" / "kcg.yaml")


def trial_wall(config) -> tuple[float, int, float]:
    """(wall seconds, 500 Hz steps, simulated seconds) of one trial's loop without recording."""
    spec, layout, robot_goal, plant, loop = build(config)
    loop.recorder = None
    start = time.perf_counter()
    end = loop.run(config.duration)
    wall = time.perf_counter() - start
    if loop.machine is not None:
        loop.machine.release()  # its engine instance serves the next run, as in run_trials
    return wall, end.steps, end.t


def _hlc_tick_us(config, n: int = 2000) -> float:
    """Median cost of one HLC tick of the KCG chart in its carrying state (no transition fires)."""
    spec, layout, robot_goal, plant, loop = build(config)
    iface = loop.interface
    machine = loop.chart.start(iface.bindings())
    iface.refresh(0.0, 0.0, None, False, 0.0)
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        machine.tick()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e6


def run_bench(repeat: int = 5) -> dict:
    config = _kcg_config()
    trial_wall(config)  # warm-up: imports, caches
    runs = [trial_wall(config) for _ in range(repeat)]
    us_per_step = statistics.median(wall / steps * 1e6 for wall, steps, _ in runs)
    rtf = statistics.median(sim / wall for wall, _, sim in runs)
    figures = {
        "closed loop, us per 500 Hz step (HLC included)": round(us_per_step, 2),
        "HLC tick, us (KCG, no transition)": round(_hlc_tick_us(config), 2),
        "KCG trial, simulated real-time factor (1 core)": round(rtf, 1),
        "KCG trial, simulated seconds": round(statistics.median(sim for _, _, sim in runs), 3),
        "intent features + LDA decision, us per sample": round(recognizer_us(config, repeat)["python"], 2),
    }
    for name, (no_fire, fire) in hlc_figures().items():
        figures[f"HLC tick, us, {name}: no transition"] = round(no_fire, 2)
        figures[f"HLC tick, us, {name}: one transition"] = round(fire, 2)
    for name, (first, fresh, reused) in start_figures().items():
        figures[f"machine start, us, {name}: first of its shape (builds the engine class)"] = round(first, 1)
        figures[f"machine start, us, {name}: a new engine instance"] = round(fresh, 1)
        figures[f"machine start, us, {name}: a released instance reseated"] = round(reused, 1)
    return figures


def print_figures(figures: dict, as_json: bool) -> None:
    """A bench's figures: one JSON object, or one aligned `name value` line each."""
    if as_json:
        print(json.dumps(figures))
        return
    width = max(map(len, figures), default=0)
    for key, value in figures.items():
        print(f"{key:{width}s}  {value}")
