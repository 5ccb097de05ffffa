"""`proactive bench --estimate [TRIALS]`: what `proactive verify hard --estimate` costs on hard's
shipped properties -- trials per second and CPU per trial-step on 1 and N workers, the share of the
array checks, and whether both runs gave the same figures. Figures only; nothing is asserted.

The CPU is the trial processes' own (`time.process_time` in each job, summed), so it reads the same
on a busy machine as on an idle one, where the wall clock does not. Each run is an estimate in a
fresh interpreter, as `proactive verify` runs one: a run in this process would leave its heap to the
next (its workers fork from it), and 10,000 trials leave a heap whose new allocations scatter.
"""

from __future__ import annotations

import multiprocessing
import statistics
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from ..verify.estimate import estimate

CHART = "hard"


def _figures(report) -> list:
    return [(r.name, r.trials, r.failures, r.interval, r.violating) for r in report.results]


def _timed(trials: int, workers: int, seed: int, out: Path) -> tuple:
    started = time.perf_counter()
    report = estimate(CHART, trials=trials, workers=workers, seed=seed, out=out)
    return time.perf_counter() - started, report


def _fresh(trials: int, workers: int, seed: int, out: Path) -> tuple:
    """(wall seconds, report) of one estimate, run in a new interpreter."""
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        return pool.submit(_timed, trials, workers, seed, out).result()


def estimate_figures(trials: int = 1000, workers: int = 2, repeat: int = 1, seed: int = 0) -> dict:
    figures: dict = {}
    seen = {}
    with tempfile.TemporaryDirectory() as tmp:
        for w in sorted({1, workers}):
            walls, cpus, seconds, checks, report = [], [], [], [], None
            for _ in range(repeat):
                wall, report = _fresh(trials, w, seed, Path(tmp) / "out")
                walls.append(wall)
                cpus.append(report.cpu_seconds / max(report.periods, 1))
                seconds.append(report.cpu_seconds)
                checks.append(report.check_seconds / max(report.cpu_seconds, 1e-9))
            seen[w] = _figures(report)
            wall = statistics.median(walls)
            name = f"{CHART}: {trials} trials x {len(report.results)} properties, {w} worker(s)"
            figures[f"{name}, wall [s]"] = round(wall, 1)
            figures[f"{CHART}: trials per second, {w} worker(s)"] = round(trials / wall, 1)
            figures[f"{CHART}: CPU of the trial processes, {w} worker(s) [s]"] = round(statistics.median(seconds), 1)
            figures[f"{CHART}: CPU per trial-step, {w} worker(s) [us]"] = round(statistics.median(cpus) * 1e6, 2)
            figures[f"{CHART}: share of the CPU in the array checks, {w} worker(s)"] = \
                round(statistics.median(checks), 3)
            figures[f"{CHART}: trial-steps per trial"] = round(report.periods / max(report.trials, 1))
        figures[f"{CHART}: same figures on 1 and {workers} worker(s)"] = seen[1] == seen[workers]
        figures[f"{CHART}: median of"] = f"{repeat} run(s) each, seed {seed}"
    return figures
