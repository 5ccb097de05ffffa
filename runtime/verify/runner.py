"""Hypothesis against the plant: each property of a file tried on drawn scenarios, failures shrunk
and written as ordinary trial configs.

How the work is split: hypothesis generates and shrinks in one process per property, and each
example runs its trial right there (hypothesis is single-process; a trial takes 20-70 ms).
Every property of a file draws from the same scenario space with the same seed, so their
example streams coincide until one fails: a trial is run once per process, checked against
*all* properties (cheap next to the trial) and the results cached by scenario. `workers` > 1
runs the properties in a pool of forked processes, each with its own cache; what a property
finds does not depend on which process ran it, so the report is the same for any worker count.

A failure is shrunk by hypothesis to its smallest scenario, written to
`OUT/<file>-<property>.yaml` (a trial config `proactive run` reproduces bit for bit: it is run
again from the written file before it is reported), with a plot marking the violation. The
example database (`.proactive/hypothesis` by default) keeps failures, so a failure found once
is tried first next time.
"""

from __future__ import annotations

import hashlib
import math
import os
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
from multiprocessing import get_context
from pathlib import Path

from hypothesis import HealthCheck, Phase, Verbosity, given, reject, settings
from hypothesis import seed as hypothesis_seed
from hypothesis.database import DirectoryBasedExampleDatabase
from hypothesis.errors import Unsatisfiable

from proactive_hri.config.errors import ProactiveError
from proactive_hri.config.source import SourceError

from .properties import PropertyFile, Violation, check_trace, default_properties, load_fresh, loaded
from .sampling import SamplingError
from .scenario import Scenario, chart_path, human_values, run_text, trial_text
from .signals import Trace

DATABASE = Path(".proactive") / "hypothesis"
OUT = Path("counterexamples")
CACHE_SIZE = 5000  # scenarios whose check results a process keeps (a few hundred bytes each)


class PropertyFailed(AssertionError, ProactiveError):
    """Raised inside the hypothesis test so that it shrinks the scenario."""


@dataclass
class PropertyResult:
    name: str
    status: str  # passed | failed | vacuous (held, but proved nothing: `violation` says why)
    examples: int  # scenarios the property applied to before any failure
    trials: int  # trials this property's search ran or found cached, shrinking included
    seconds: float
    doc: str = ""
    violation: str | None = None
    scenario: dict | None = None
    counterexample: str | None = None
    plot: str | None = None
    reproduced: bool | None = None


@dataclass
class Report:
    chart: str
    properties: str
    seed: int
    examples: int
    workers: int
    seconds: float
    results: list[PropertyResult] = field(default_factory=list)

    @property
    def failed(self) -> bool:
        return any(r.status == "failed" for r in self.results)  # a vacuous property proved nothing, but broke nothing

    def to_dict(self) -> dict:
        return {**{k: v for k, v in asdict(self).items() if k != "results"},
                "failed": self.failed, "results": [asdict(r) for r in self.results]}


# ---------------------------------------------------------------- one process's trials

_CACHE: dict = {}  # a scenario's outcomes (`outcomes`), this process's since its command began (`verify`)


_QUEUE = None  # in a worker process: where its progress goes (verify's relay thread reads it)


def _report_to(queue) -> None:
    global _QUEUE
    _QUEUE = queue


def _relay(queue, progress) -> None:
    """The parent's side of the workers' progress, in the order it arrives, until None."""
    for item in iter(queue.get, None):
        progress(*item)


def trial_name(pf: PropertyFile, prop: str) -> str:
    return f"{pf.name}-{prop}"


def trace_of(pf: PropertyFile, scenario: Scenario, at: Path) -> Trace:
    """The scenario's trial against the file's chart, as a trial config at `at` would run (`at`'s folder
    may not exist yet). The one route of the command and of the pytest plugin."""
    text = trial_text(scenario, str(pf.chart.resolve()), at.stem, at=at)
    return Trace(run_text(text, at), pf.shape, human_values(scenario.partner, at.parent))


def refused(exc: SourceError) -> bool:
    """The plant refused the drawn subject (its force_limit above the drawn force_limit_max): not a
    scenario at all, so hypothesis is told to draw another, not that the property failed."""
    return (exc.key or "").startswith("partner")


def outcomes(pf: PropertyFile, scenario: Scenario, out: Path, refusals: list | None = None) -> dict:
    """name -> Violation | None | 'n/a' for every property of the file, once per scenario and process.
    A scenario the plant refuses is rejected (hypothesis draws another), its reason put in `refusals`."""
    key = (str(pf.path), str(pf.chart), scenario.key())
    cached = _CACHE.get(key)
    if cached is None:
        try:
            trace = trace_of(pf, scenario, out / "scenario.yaml")
        except SourceError as exc:
            if not refused(exc):
                raise
            cached = ("refused", exc.problem)  # (its place is the scratch config's, not the user's)
        else:
            cached = check_trace(pf, trace)
        if len(_CACHE) >= CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = cached
    if isinstance(cached, tuple):
        if refusals is not None:
            refusals.append(cached[1])
        reject()
    return cached


def check_property(props: str, chart: str, name: str, examples: int, seed: int, database: str | None,
                   out: str, plot: bool = True, progress=None) -> PropertyResult:
    """Let hypothesis try to break one property; shrink and write a failure.

    `progress(name, counts, examples)` after every trial: `counts` has the property's `examples` so
    far, its `trials` (shrinking included) and whether it is `shrinking` a failure."""
    if progress is None and _QUEUE is not None:
        progress = lambda *item: _QUEUE.put(item)  # noqa: E731 - a worker's progress, to the parent
    pf = loaded(props, chart)
    prop = pf.property(name)
    out_dir = Path(out).resolve()
    counts = {"examples": 0, "trials": 0}
    failure: dict = {}
    refusals: list = []
    started = time.perf_counter()

    @settings(max_examples=examples, deadline=None, derandomize=False, report_multiple_bugs=False,
              suppress_health_check=list(HealthCheck), verbosity=Verbosity.quiet, print_blob=False,
              database=DirectoryBasedExampleDatabase(database) if database else None,
              phases=(Phase.explicit, Phase.reuse, Phase.generate, Phase.shrink))
    @hypothesis_seed(seed)
    @given(pf.space.strategy())
    def search(scenario):
        counts["trials"] += 1
        result = outcomes(pf, scenario, out_dir, refusals)[name]
        if result != "n/a" and not failure:
            counts["examples"] += 1
        if progress:
            progress(name, {**counts, "shrinking": bool(failure)}, examples)
        if result == "n/a":
            return
        if isinstance(result, Violation):
            failure["scenario"], failure["violation"] = scenario, result  # the last one is the shrunk one
            raise PropertyFailed(result.line())

    # One database entry per (file, property, chart): a fixed chart replays the failure of its buggy copy.
    digest = f"{pf.name}/{name}/{pf.chart.name}/{prop.form}:{prop.text}:{prop.then}:{prop.within}"
    search.hypothesis.inner_test._hypothesis_internal_add_digest = hashlib.sha256(digest.encode()).digest()
    try:
        search()
    except PropertyFailed:
        pass
    except Unsatisfiable:  # every scenario drawn was refused: nothing was tried
        raise SamplingError(f"{name}: the plant refused every one of the {len(refusals)} scenarios drawn from `given:` "
                            f"(the last: {refusals[-1] if refusals else 'none'}); give the partner values it can "
                            "be built with") from None
    vacuous = None if failure else _vacuous(prop, counts["examples"])
    result = PropertyResult(name, "failed" if failure else "vacuous" if vacuous else "passed", counts["examples"],
                            counts["trials"], 0.0, prop.doc, violation=vacuous)
    if failure:
        write_counterexample(pf, prop.name, failure["scenario"], failure["violation"], out_dir, plot, result)
    result.seconds = round(time.perf_counter() - started, 2)
    return result


def _vacuous(prop, examples: int) -> str | None:
    """Why a property that never failed proved nothing: it holds whatever a trial does, or no scenario met its `where:`."""
    def folds(compiled, value: bool) -> bool:
        return compiled is not None and compiled.const and compiled.value is not None and bool(compiled.value) is value

    if prop.form in ("always", "eventually", "at_end") and folds(prop.main, True) or \
            prop.form == "never" and folds(prop.main, False):
        return f"`{prop.text}` folds to {prop.form != 'never'}: it holds whatever the trial does"
    if prop.form == "whenever" and (folds(prop.main, False) or folds(prop.consequence, True)):
        return f"`whenever: {prop.text}, then: {prop.then}` holds whatever the trial does"
    if examples == 0:
        return "no scenario drawn met its `where:`: it was never checked"
    return None


def write_counterexample(pf, name, scenario, violation, out_dir: Path, plot: bool, result: PropertyResult) -> None:
    """The shrunk scenario as a trial config, run again from the file: it must fail the same way."""
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{trial_name(pf, name)}.yaml"
    text = trial_text(scenario, os.path.relpath(pf.chart.resolve(), out_dir), path.stem,
                      doc=f"counterexample of {pf.name}: {name}: {violation.line()}", at=path)
    path.write_text(text, encoding="utf-8")
    trace = Trace(run_text(path.read_text(encoding="utf-8"), path), pf.shape, human_values(scenario.partner, out_dir))
    again = pf.property(name).check(trace)
    result.reproduced = again is not None and again.row == violation.row and again.message == violation.message
    result.violation = violation.line()
    result.scenario = asdict(scenario)
    result.counterexample = os.path.relpath(path)
    if plot:
        from ..plot import plot_trial

        png = path.with_suffix(".png")
        plot_trial(trace.result, png, marks=[(violation.t, f"{name} violated")])
        result.plot = os.path.relpath(png)


# ---------------------------------------------------------------- a whole file


def verify(chart: str | Path, properties: str | Path | None = None, examples: int | None = None, workers: int = 1,
           seed: int = 0, database: str | Path | None = DATABASE, out: str | Path = OUT, plot: bool = True,
           progress=None) -> Report:
    """Every property of a file against a chart (a shipped name or a path). Bad input raises `SourceError`.

    `progress`: called after each trial (see `check_property`) and, as `progress(name, None, result)`,
    as each property ends; with workers, from one thread of this process, in the order reports arrive."""
    chart_file = chart_path(chart)
    props = Path(properties) if properties is not None else default_properties(chart_file)
    _CACHE.clear()  # the chart or its properties may have changed
    pf = load_fresh(props, chart_file)  # every problem, before any trial
    n = examples if examples is not None else pf.examples
    db = str(Path(database).resolve()) if database else None
    args = [(str(props), str(chart_file), p.name, n, seed, db, str(out), plot) for p in pf.properties]
    started = time.perf_counter()
    results: dict[str, PropertyResult] = {}
    workers = max(1, min(workers, len(args)))
    if workers == 1:
        for a in args:
            results[a[2]] = check_property(*a, progress=progress)
            if progress:
                progress(a[2], None, results[a[2]])
    else:
        context = get_context("fork" if sys.platform == "linux" else "spawn")
        queue = context.Queue() if progress else None  # the workers' per-trial progress, relayed here
        relay = threading.Thread(target=_relay, args=(queue, progress), daemon=True) if progress else None
        if relay:
            relay.start()
        try:
            with ProcessPoolExecutor(workers, mp_context=context, initializer=_report_to,
                                     initargs=(queue,)) as pool:
                futures = {pool.submit(check_property, *a): a[2] for a in args}
                for future in as_completed(futures):
                    results[futures[future]] = future.result()
                    if progress:
                        queue.put((futures[future], None, results[futures[future]]))
        finally:
            if relay:
                queue.put(None)
                relay.join()
    return Report(str(chart), str(props), seed, n, workers, round(time.perf_counter() - started, 2),
                  [results[p.name] for p in pf.properties])


def finite(value: float) -> bool:
    return value is not None and math.isfinite(value)
