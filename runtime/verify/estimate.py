"""How often each property fails: `proactive verify CHART --estimate`.

Scenarios are drawn from the file's `given:` by plain seeded Monte Carlo (`sampling.py`), run as
ordinary trials in the lock-step engine (`runtime.trial.run_trials`) in chunks of consecutive
trial numbers, and every property is checked on every trial on the recorded arrays
(`vectorised.py`), a batch of ended trials at a time, their recordings dropped once checked; only
the recorder columns the properties read are recorded (`signals.columns_read`). Per
property the report gives the fraction of the trials its `where:` admits that violated it, with
an exact Clopper-Pearson interval (`intervals.py`): at confidence C for a fixed `trials`; for a
target `width`, the confidence sequence of `sequential.py`, valid whichever look it stops at.

Trial i's scenario depends on (seed, i) alone and a trial's result on its scenario alone, so the
same seed gives the same draws and the same figures on 1 or N workers and on Dask: chunks are
put back in trial order before anything is counted. A drawn subject the plant refuses (its
force limits cross) is no scenario of the population: it is counted as refused and left out.
"""

from __future__ import annotations

import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from proactive_hri.config.source import SourceError, Where, located
from proactive_hri.config.wording import counted

from ..config import trial_config_from
from ..trial import run_trials
from .intervals import clopper_pearson
from .properties import PropertyFile, default_properties, load_fresh, loaded
from .runner import OUT, refused
from .sampling import Sampler, SamplingError
from .scenario import chart_path, human_values, trial_text
from .sequential import FIRST, Sequence, schedule
from .signals import Trace, columns_read
from .vectorised import Batch, check

DEFAULT_TRIALS = 1000  # without --trials or --width
DEFAULT_CAP = 100_000  # with --width and no --trials: the most trials it may take
# Consecutive trials per job at most: the job's trials run as one lock-step batch, `run_trials`'s width at
# once, each ended trial's lane taken by the next, so a job's batch is full but for its last trials. Few, long
# jobs: every job ends with a tail of lanes emptying (its longest trials), its periods' fixed cost over few lanes.
CHUNK = 8192
CHECK_ROWS = 200_000  # recorded periods of ended trials checked together (memory: ~40 bytes a period a signal)
SHOWN = 10  # violating trials listed per property in the text report


@dataclass
class Chunk:
    """What one job found: trials start .. stop - 1, per property whether it applied and was violated."""

    start: int
    stop: int
    applies: np.ndarray  # (properties, trials) bool
    violated: np.ndarray
    refused: list  # trial numbers the plant refused
    why_refused: str | None  # the first refusal's reason
    messages: dict  # (property index, trial number) -> the violation's line
    periods: int  # recorded periods (trial-steps) run
    cpu: float  # s of this job's process
    check_cpu: float = 0.0  # s of it in the array checks


@dataclass
class PropertyEstimate:
    name: str
    form: str
    doc: str
    where: str | None
    trials: int  # trials its `where:` admitted
    failures: int
    fraction: float | None
    interval: list
    violating: list = field(default_factory=list)  # trial numbers
    messages: dict = field(default_factory=dict)  # trial number -> the violation's line
    written: dict = field(default_factory=dict)  # trial number -> the config written for it


@dataclass
class EstimateReport:
    chart: str
    properties: str
    seed: int
    confidence: float
    width: float | None
    trials: int  # drawn
    refused: int
    workers: int
    executor: str
    stopped: str  # why it stopped
    procedure: str
    population: list
    seconds: float
    cpu_seconds: float  # of the processes that ran the trials, summed
    check_seconds: float  # CPU of it in the array checks
    periods: int  # trial-steps run (recorded 500 Hz periods)
    looks: list = field(default_factory=list)  # trial counts looked at
    results: list[PropertyEstimate] = field(default_factory=list)

    def to_dict(self) -> dict:
        return asdict(self)


# ---------------------------------------------------------------- one job, in whichever process runs it

def scenario_of(pf: PropertyFile, seed: int, i: int):
    return Sampler(pf.space, pf.path.parent).draw(seed, i)


def run_chunk(props: str, chart: str, seed: int, start: int, stop: int, out: str) -> Chunk:
    """Trials start .. stop - 1 of `seed`: drawn, run in lock-step, every property checked on their arrays."""
    cpu = time.process_time()
    pf = loaded(props, chart)
    sampler = Sampler(pf.space, pf.path.parent)
    at = Path(out).resolve() / "scenario.yaml"
    behaviour = str(pf.chart.resolve())
    n, count = stop - start, len(pf.properties)
    applies, violated = np.zeros((count, n), bool), np.zeros((count, n), bool)
    messages: dict = {}
    refusals: list = []
    why: list = []  # the refusals' reasons (the first is reported)
    scenarios = [sampler.draw(seed, i) for i in range(start, stop)]
    configs, ran = [], []  # the configs built, and which trial (j) each is
    here = Where(str(at), 1, 1)
    for j, (i, scenario) in enumerate(zip(range(start, stop), scenarios)):
        # the mapping `trial_text` would write, as reading it back gives it (a written failure is that text)
        raw = located(scenario.trial(behaviour, f"{pf.name}-{i}"), here)
        try:
            configs.append(trial_config_from(raw, at))
        except SourceError as exc:
            if not refused(exc):
                raise
            refusals.append(i)
            why.append(exc.problem)
            continue
        ran.append(j)
    pending: list = []  # (j, Trace) of ended trials not yet checked
    periods = [0, 0]  # all, pending
    spent = [0.0]  # CPU in the checks

    def flush() -> None:
        if not pending:
            return
        began = time.process_time()
        batch = Batch([trace for _, trace in pending])
        js = np.array([j for j, _ in pending])
        for p, prop in enumerate(pf.properties):
            verdicts = check(prop, batch)
            applies[p, js] = verdicts.applies
            violated[p, js] = verdicts.violated
            for b, line in verdicts.messages.items():
                messages[(p, start + int(js[b]))] = line
        for _, trace in pending:
            trace.result.recorder = None  # checked: its periods need not be kept
        pending.clear()
        periods[1] = 0
        spent[0] += time.process_time() - began

    def ended(k: int, entry) -> None:
        j = ran[k]
        if isinstance(entry, SourceError) and refused(entry):
            refusals.append(start + j)
            why.append(entry.problem)
            return
        if isinstance(entry, BaseException):
            raise entry
        trace = Trace(entry, pf.shape, human_values(scenarios[j].partner, at.parent))
        pending.append((j, trace))
        periods[0] += trace.rows
        periods[1] += trace.rows
        if periods[1] >= CHECK_ROWS:
            flush()

    # only the recorder columns the properties read are recorded (the others are NaN, never read)
    run_trials(configs, record=True, on_result=ended, columns=columns_read(n for p in pf.properties for n in p.names))
    flush()
    return Chunk(start, stop, applies, violated, refusals, why[0] if why else None, messages, periods[0],
                 time.process_time() - cpu, spent[0])


# ---------------------------------------------------------------- the whole estimate


PROCEDURE_FIXED = "exact Clopper-Pearson interval at {c:g} % over a fixed number of trials"
PROCEDURE_SEQUENTIAL = ("confidence sequence: a look after {first}, {second}, {third}, ... trials (doubling), look k's "
                        "Clopper-Pearson interval at level 1 - alpha/((k+1)(k+2)), intersected over the looks "
                        "(a union bound: every look's interval holds at once with {c:g} % confidence, so stopping "
                        "at the first look where all are narrower than {w:g} keeps it)")


def estimate(chart, properties=None, trials: int | None = None, width: float | None = None, confidence: float = 0.95,
             workers: int = 1, seed: int = 0, executor: str = "process", scheduler: str | None = None,
             out=OUT, write: bool = False, progress=None, first: int = FIRST) -> EstimateReport:
    """Every property's failure rate over the file's `given:` population. Bad input raises `SourceError`;
    `progress(text)` hears a line per chunk of trials done (with `width`, per look); `first`: the
    trials before the first look of `width`'s sequence."""
    from ..study.executors import make_executor

    chart_file = chart_path(chart)
    props = Path(properties) if properties is not None else default_properties(chart_file)
    pf = load_fresh(props, chart_file)  # every problem, before any trial; the jobs' own (`loaded`)
    sampler = Sampler(pf.space, pf.path.parent)
    population = sampler.describe()
    cap = trials if trials is not None else (DEFAULT_CAP if width is not None else DEFAULT_TRIALS)
    looks = schedule(cap, first) if width is not None else [cap]
    out_dir = Path(out)
    pool = make_executor(executor, workers, scheduler, cap)
    pool.start()
    started = time.perf_counter()
    chunks: list[Chunk] = []
    sequences = [Sequence(confidence) for _ in pf.properties]
    done, stopped, looked = 0, f"{cap} trials", []
    try:
        for k, n in enumerate(looks):
            jobs = pool.workers * -(-(n - done) // (pool.workers * CHUNK))  # every worker as busy, however short the look
            size = max(1, -(-(n - done) // jobs))
            for chunk in pool.map(run_chunk, [(str(props), str(chart_file), seed, a, min(a + size, n), str(out_dir))
                                              for a in range(done, n, size)]):
                chunks.append(chunk)
                if progress and width is None:
                    progress(f"{sum(c.stop - c.start for c in chunks)}/{cap} trials")
            done = n
            looked.append(n)
            if width is None:
                continue
            applies, violated, _ = _stack(chunks, len(pf.properties))
            for p, seq in enumerate(sequences):
                seq.update(k, int(violated[p].sum()), int(applies[p].sum()))
            widest = max((s.width for s in sequences), default=0.0)
            if progress:
                progress(f"look {k + 1}: {n} trials, widest interval {widest:.4f}")
            if widest < width:
                stopped = f"every interval narrower than {width:g} after {n} trials"
                break
        else:
            if width is not None:
                stopped = f"the cap of {cap} trials (--trials), intervals not all narrower than {width:g}"
    finally:
        pool.close()
    applies, violated, refusals = _stack(chunks, len(pf.properties))
    if done and len(refusals) == done:  # no scenario of the population could be built: nothing was estimated
        first = next(c.why_refused for c in sorted(chunks, key=lambda c: c.start) if c.why_refused)
        raise SamplingError(f"the plant refused every one of the {counted(done, 'trial')} drawn from `given:` (the "
                            f"first: {first}); give the partner values it can be built with")
    messages = {key: line for c in chunks for key, line in c.messages.items()}
    results = []
    for p, prop in enumerate(pf.properties):
        m, f = int(applies[p].sum()), int(violated[p].sum())
        interval = sequences[p].interval if width is not None else clopper_pearson(f, m, confidence)
        bad = [int(i) for i in np.flatnonzero(violated[p])]
        results.append(PropertyEstimate(prop.name, prop.form, prop.doc, prop.where_text, m, f,
                                        f / m if m else None, [float(interval[0]), float(interval[1])], bad,
                                        {i: messages[(p, i)] for i in bad}))
    if write:
        _write(pf, seed, results, out_dir)
    if width is None:
        procedure = PROCEDURE_FIXED.format(c=confidence * 100)
    else:
        procedure = PROCEDURE_SEQUENTIAL.format(first=first, second=2 * first, third=4 * first, c=confidence * 100,
                                                w=width)
    return EstimateReport(str(chart), str(props), seed, confidence, width, done, len(refusals), pool.workers, executor,
                          stopped, procedure, population, round(time.perf_counter() - started, 2),
                          round(sum(c.cpu for c in chunks), 2), round(sum(c.check_cpu for c in chunks), 2),
                          sum(c.periods for c in chunks), looked, results)


def _stack(chunks: list[Chunk], count: int):
    """The chunks' verdicts in trial order (they arrive in any), refused trials left out."""
    ordered = sorted(chunks, key=lambda c: c.start)
    if not ordered:
        return np.zeros((count, 0), bool), np.zeros((count, 0), bool), []
    applies = np.concatenate([c.applies for c in ordered], axis=1)
    violated = np.concatenate([c.violated for c in ordered], axis=1)
    refusals = sorted(i for c in ordered for i in c.refused)
    return applies, violated, refusals


def _write(pf: PropertyFile, seed: int, results: list[PropertyEstimate], out_dir: Path) -> None:
    """Each violating trial as a trial config `proactive run` reproduces: OUT/<file>-<property>-<trial>.yaml."""
    out_dir.mkdir(parents=True, exist_ok=True)
    sampler = Sampler(pf.space, pf.path.parent)
    for r in results:
        for i in r.violating:
            path = out_dir / f"{pf.name}-{r.name}-{i}.yaml"
            doc = f"trial {i} of seed {seed} of the estimate of {pf.name}: {r.name}: {r.messages[i]}"
            text = trial_text(sampler.draw(seed, i), os.path.relpath(pf.chart.resolve(), out_dir.resolve()), path.stem,
                              doc=doc, at=path)
            path.write_text(text, encoding="utf-8")
            r.written[i] = os.path.relpath(path)
