"""`proactive bench --batch`: the lock-step engine against the scalar loop, on the paper study's trials.

- CPU per trial-step (one 500 Hz period of one trial) at batch sizes 1 (the scalar loop), 7 and
  240 in the engine (a batch narrower than `runtime.trial.NARROWEST` runs the scalar loop unless
  forced, as here), all trials recorded as a study records them (1 period in 10); and with 240
  lanes kept full, the trials of a 4-point sweep joining as others end (the paper study's own 240
  thin out as their shorter trials end: 123 run per period on average, fewer than 40 in a third
  of the periods);
- where it goes, per part (plant, partner, laws, recogniser, HLC, recording): the scalar loop's
  parts are timed by wrapping their methods (the wrapper's own cost, measured, is taken off; what
  no wrapper covers -- the loop's own arithmetic and the rows it records -- is "loop and
  recording"), the engine's by the laps it takes between its parts (`LockStep.lap`); HLC is the machines' starts
  and ticks and the interface's refresh in the first, the whole 50 Hz block in the second; and
  the engine's thin end: its periods with fewer trials running than act as one human batch;
- one `proactive run` trial's real-time factor on one core (loop only, as `proactive bench`, and
  the whole `run_trial` with building).

Figures only, medians of `repeat` runs; nothing is asserted.
"""

from __future__ import annotations

import statistics
import time
from collections import defaultdict
from contextlib import contextmanager

from ..config import load_trial_config, trial_config_from
from ..paths import specs_dir
from ..study.config import parse_study_config
from ..trial import run_trial, run_trials
from .loop import trial_wall
from .study import sweep_text

# Each bench imports what it measures when it runs: `proactive bench` loads only the figures asked for.

PARTS = ("plant", "partner", "laws", "recogniser", "HLC", "recording")
KEPT_FULL_POINTS = 4  # F_abort values of the sweep whose trials keep a batch of 240 full


def study_trials(n: int | None = None, sweep_points: int = 0) -> list:
    """The paper study's trial configs (the first `n`), or those of its sweep over `sweep_points`
    values of F_abort (as `proactive bench --sweep` runs it)."""
    path = specs_dir() / "studies" / "paper.yaml"
    text = sweep_text(sweep_points) if sweep_points else path.read_text()
    config = parse_study_config(text, path)
    tasks = config.tasks()[:n]
    return [trial_config_from(config.trial_raw(task), config.path) for task in tasks]


def us_per_trial_step(configs: list, batch: int, repeat: int) -> tuple[float, int]:
    """(median CPU us per trial-step, trial-steps) of running `configs` at `batch`."""
    runs = []
    for _ in range(repeat):
        start = time.process_time()
        results = run_trials(configs, record=True, record_every=10, batch=batch, narrowest=2)
        runs.append(time.process_time() - start)
    steps = sum(r.end.steps for r in results)
    return statistics.median(runs) / steps * 1e6, steps


@contextmanager
def _wrapped(targets: dict):
    """Time every call of the methods in `targets` ({part: [(class, name), ...]}) into a dict."""
    spent, calls, saved = defaultdict(float), defaultdict(int), []
    clock = time.perf_counter

    def wrap(cls, name, part):
        inner = getattr(cls, name)

        def timed(*args, **kwargs):
            start = clock()
            try:
                return inner(*args, **kwargs)
            finally:
                spent[part] += clock() - start
                calls[part] += 1

        saved.append((cls, name, inner))
        setattr(cls, name, timed)

    for part, methods in targets.items():
        for cls, name in methods:
            wrap(cls, name, part)
    try:
        yield spent, calls
    finally:
        for cls, name, inner in saved:
            setattr(cls, name, inner)


def _wrapper_cost(n: int = 20000) -> float:
    """Seconds a timing wrapper adds to one call (of a method with three arguments, as most here)."""
    class Probe:
        def call(self, a, b, c):
            return None

    probe = Probe()
    start = time.perf_counter()
    for _ in range(n):
        probe.call(1.0, 2.0, 3.0)
    bare = time.perf_counter() - start
    with _wrapped({"probe": [(Probe, "call")]}):
        start = time.perf_counter()
        for _ in range(n):
            probe.call(1.0, 2.0, 3.0)
        wrapped = time.perf_counter() - start
    return max(0.0, (wrapped - bare) / n)


def scalar_parts(configs: list) -> dict[str, float]:
    """us per trial-step of each part in the scalar loop (batch of one)."""
    from proactive_hri.plant.goals import GoalLayout
    from proactive_hri.plant.humans.model import HumanPartner
    from proactive_hri.plant.scripted import ScriptedPartner
    from proactive_hri.plant.tray import TrayWorld

    from ..control.action_force import ActionForce
    from ..control.admittance import Admittance
    from ..control.filters import WrenchFilter
    from proactive_hri.statecharts.compiler import Chart
    from proactive_hri.statecharts.machine import Machine

    from ..control.interface import RobotInterface
    from ..control.loop import ControlLoop
    from ..control.safety import SafetySupervisor
    from ..intent.recognizer import LdaRecognizer

    targets = {
        "plant": [(TrayWorld, "step"), (TrayWorld, "read"), (TrayWorld, "command")],
        "partner": [(HumanPartner, "act"), (ScriptedPartner, "act")],
        "laws": [(WrenchFilter, "update"), (Admittance, "step"), (Admittance, "toward"), (ActionForce, "step"),
                 (SafetySupervisor, "sample_ok"), (GoalLayout, "at_goal"), (GoalLayout, "direction")],
        "recogniser": [(LdaRecognizer, "__call__")],
        "HLC": [(Chart, "start"), (Machine, "tick"), (RobotInterface, "refresh")],
    }
    overhead = _wrapper_cost()
    with _wrapped({"loop": [(ControlLoop, "run")]}) as (bare, _):
        results = run_trials(configs, record=True, record_every=10, batch=1)
    with _wrapped(targets) as (spent, calls):
        run_trials(configs, record=True, record_every=10, batch=1)
    steps = sum(r.end.steps for r in results)
    parts = {part: spent[part] - calls[part] * overhead for part in targets}
    parts["plant"] -= parts["partner"]  # the partner acts inside the plant's step
    parts["recording"] = bare["loop"] - sum(parts.values())  # the loop's own arithmetic and the rows it records
    return {part: parts[part] / steps * 1e6 for part in PARTS}


def lockstep_parts(configs: list) -> tuple[dict[str, float], dict[str, float]]:
    """us per trial-step of each part in the lock-step engine (all `configs` in one batch); and
    the thin end of the batch: its periods with fewer trials running than act as one human batch
    (`plant.trays.HUMANS_NARROWEST`), how many, and their share of the periods' time."""
    from proactive_hri.plant.trays import HUMANS_NARROWEST

    from ..control import lockstep

    spent = defaultdict(float)
    last = [0.0]
    thin = defaultdict(float)

    def lap(part: str) -> None:
        now = time.perf_counter()
        spent[part] += now - last[0]
        last[0] = now

    step = lockstep.LockStep._step

    def timed_step(self, *args):
        self.lap = lap
        last[0] = started = time.perf_counter()
        step(self, *args)
        elapsed = time.perf_counter() - started
        narrow = len(self._lanes) < HUMANS_NARROWEST
        thin["periods"] += 1
        thin["time"] += elapsed
        thin["thin periods"] += narrow
        thin["thin time"] += elapsed if narrow else 0.0

    lockstep.LockStep._step = timed_step
    try:
        results = run_trials(configs, record=True, record_every=10, batch=len(configs), narrowest=2)
    finally:
        lockstep.LockStep._step = step
    steps = sum(r.end.steps for r in results)
    ends = {f"periods with fewer than {HUMANS_NARROWEST} trials running": thin["thin periods"],
            "periods in all": thin["periods"],
            "their share of the periods' time, %": round(100 * thin["thin time"] / thin["time"], 1)}
    return {part: spent[part] / steps * 1e6 for part in PARTS}, ends


def real_time_factor(name: str, repeat: int) -> tuple[float, float]:
    """(loop only, whole run_trial) real-time factors of one shipped trial, unrecorded, medians."""
    config = load_trial_config(specs_dir() / "trials" / f"{name}.yaml")
    run_trial(config, record=False)  # warm-up: imports, caches
    loops, wholes = [], []
    for _ in range(repeat):
        wall, _, simulated = trial_wall(config)
        loops.append(simulated / wall)
        start = time.perf_counter()
        result = run_trial(config, record=False)
        wholes.append(result.end.t / (time.perf_counter() - start))
    return statistics.median(loops), statistics.median(wholes)


def batch_figures(repeat: int = 3) -> dict:
    figures: dict = {}
    every = study_trials()
    few = every[:84]  # 12 batches of 7
    for size, configs in ((1, every), (7, few), (len(every), every)):
        us, steps = us_per_trial_step(configs, size, repeat)
        figures[f"CPU us per trial-step, batch {size} ({len(configs)} trials, {steps} trial-steps)"] = round(us, 2)
    # A fixed set of trials thins as its shorter trials end; lanes refilled from a sweep stay full.
    swept = study_trials(sweep_points=KEPT_FULL_POINTS)
    us, steps = us_per_trial_step(swept, len(every), repeat)
    figures[f"CPU us per trial-step, batch {len(every)} kept full ({len(swept)} trials of a {KEPT_FULL_POINTS}-point "
            f"sweep, {steps} trial-steps)"] = round(us, 2)
    engine, thin = lockstep_parts(every)
    for label, parts in (("scalar loop (batch 1)", scalar_parts(every)), (f"lock-step (batch {len(every)})", engine)):
        for part in PARTS:
            figures[f"{label}: {part}, us per trial-step"] = round(parts[part], 2)
    for name, value in thin.items():
        figures[f"lock-step (batch {len(every)}) thinning: {name}"] = int(value) if name.startswith("periods") else value
    for name in ("soft_vs_soft_diff", "kcg"):
        loop_only, whole = real_time_factor(name, max(repeat, 5))
        figures[f"proactive run {name}: real-time factor, loop (1 core)"] = round(loop_only, 1)
        figures[f"proactive run {name}: real-time factor, build + loop (1 core)"] = round(whole, 1)
    return figures
