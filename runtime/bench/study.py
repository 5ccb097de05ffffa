"""`proactive bench --study CONFIG`: how long a whole study takes, run as a user runs it.

Each repeat runs `proactive study CONFIG --out <temporary dir> --workers N --quiet` in a fresh
interpreter (imports, worker start-up, trials, report and figures all count) and times its wall
clock; the CPU of the study and all its worker processes comes from `getrusage(RUSAGE_CHILDREN)`.
The median wall time is the figure to quote; the machine's noise shows in min and max. The cost
of the results log's checksums is timed on the first run's results.jsonl: reading and verifying
every line, as `--resume` and the report do.
"""

from __future__ import annotations

import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from proactive_hri.config.errors import ProactiveError

from ..study.log import RESULTS, check_log, read_rows

# Each bench imports what it measures when it runs: `proactive bench` loads only the figures asked for.


class StudyBenchError(ProactiveError):
    """The benchmarked study failed (its own message is passed on)."""


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _verify_ms(results: Path, repeat: int = 5) -> float:
    """Median ms to read and verify a results file."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        check_log(results)
        times.append(time.perf_counter() - start)
    return statistics.median(times) * 1e3


def _run_once(config: Path, workers: int) -> tuple[float, float, list[dict], float]:
    """(wall s, CPU s, result rows, verify ms) of one study run in a fresh interpreter."""
    with tempfile.TemporaryDirectory(prefix="proactive-bench-") as tmp:
        out = Path(tmp) / "study"
        command = [sys.executable, "-m", "proactive_hri", "study", str(config), "--out", str(out),
                   "--workers", str(workers), "--quiet"]
        cpu = _children_cpu()
        start = time.perf_counter()
        done = subprocess.run(command, capture_output=True, text=True)
        wall = time.perf_counter() - start
        cpu = _children_cpu() - cpu
        if done.returncode != 0:
            last = (done.stderr.strip().splitlines() or ["no message"])[-1]
            raise StudyBenchError(f"the study failed (exit {done.returncode}): {last}")
        return wall, cpu, read_rows(out / RESULTS), _verify_ms(out / RESULTS)


def study_figures(config: Path, workers: int, repeat: int) -> dict:
    runs = [_run_once(config, workers) for _ in range(repeat)]
    walls = [run[0] for run in runs]
    rows = runs[0][2]
    simulated = sum(r.get("duration_s") or 0.0 for r in rows)
    cpu = statistics.median(run[1] for run in runs)
    return {
        f"study {config.name}: trials": len(rows),
        f"study {config.name}: simulated seconds": round(simulated, 1),
        f"study wall s, {workers} workers (median of {repeat})": round(statistics.median(walls), 2),
        "study wall s, min": round(min(walls), 2),
        "study wall s, max": round(max(walls), 2),
        "study CPU s, all processes (median)": round(cpu, 2),
        "study CPU ms per simulated second (all work)": round(cpu / simulated * 1e3, 2) if simulated else None,
        f"results.jsonl read and verified, ms ({len(rows)} rows)": round(runs[0][3], 2),
    }


SWEPT = "F_abort"  # a parameter of every shipped behaviour (behaviours/common.yaml), swept for the sweep figure


def sweep_text(points: int) -> str:
    """The paper's study config swept over `points` values of F_abort (30 N up, in steps of 2 N),
    its population named by absolute path (the text may be written anywhere)."""
    from ..paths import specs_dir

    paper = specs_dir() / "studies" / "paper.yaml"
    values = [30.0 + 2.0 * i for i in range(points)]  # N
    text = paper.read_text().replace("overrides: {}", "overrides: {}\nsweep: {%s: %s}" % (SWEPT, values), 1)
    return text.replace("population: population ", "population: %s " % (specs_dir() / "humans" / "population.yaml"), 1)


def sweep_figures(points: int, workers: int, repeat: int) -> dict:
    """The paper's study over `points` values of F_abort, as one study."""
    with tempfile.TemporaryDirectory(prefix="proactive-sweep-") as tmp:
        config = Path(tmp) / "paper-sweep.yaml"
        config.write_text(sweep_text(points))
        runs = [_run_once(config, workers) for _ in range(repeat)]
    walls = [run[0] for run in runs]
    return {
        f"sweep of {points} x {SWEPT}: trials": len(runs[0][2]),
        f"sweep wall s, {workers} workers (median of {repeat})": round(statistics.median(walls), 2),
        "sweep CPU s, all processes (median)": round(statistics.median(run[1] for run in runs), 2),
    }
