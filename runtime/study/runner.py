"""Running a study: every trial, in parallel, each result on disk the moment it finishes.

`DIR/results.jsonl` gets one checksummed JSON line per finished trial (an error row if the trial
raised), synced, so an interrupted study loses nothing and `--resume` skips what is done; one
study at a time owns DIR (`log.py` has the locking and repair protocol). `DIR/manifest.json` ties
the directory to the study's content; the report (`report.md`, `report.json`, plots) is written
only once every planned trial has exactly one verified row, so a half-finished directory never
looks complete.
"""

from __future__ import annotations

import functools
import importlib.util
import itertools
import json
import os
import sys
from collections.abc import Mapping
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

import numpy as np

from proactive_hri.config.errors import InputError, ProactiveError, WriteRefused
from proactive_hri.config.source import SourceError
from proactive_hri.config.wording import among, counted

from ..config import trial_config_from
from ..outcome import summarise
from ..trial import BATCH, build, run_trials
from .config import StudyConfig, Task, keep_parsed, parsed_study
from .executors import Executor, SideProcessError, cpu_count, make_executor
from .figures import RECORDINGS, ReportFigures, pick_examples
from .inputs import Inputs, inputs_of
from .log import LOCK, REJECTED, RESULTS, Appender, FolderLock, check_log, repair
from .progress import Progress
from ..files import write_atomic
from .report import write_report

STUDY_RECORD_EVERY = 10  # record at the HLC rate: exact dwell times, a fifth of the cost of every period
MANIFEST = "manifest.json"


class StudyError(InputError):
    """A study that cannot start or continue as asked (printed as one line, exit 2)."""


class _Unwritten(ProactiveError):
    """A row could not be appended (args[0]: the OSError); raised through the executor, which stops."""


def intent_accuracy(result, robot_goal: int | None = None) -> dict[str, int]:
    """Recogniser samples while the human actively leads toward a goal, scored two ways.

    Judged: recorded samples after grasp where the recogniser is not idle and the human is leading
    (from its `lead` or `goal_swap` event until it `follow`s or `help`s). Goal identity: the
    recognised goal is the one the human is heading for. Conflict detection (trials with a robot
    goal only): the reading differs from the robot's goal exactly when the heading does -- what
    Hard goal's cycle acts on, right even when the goal read is the wrong one of two others.
    """
    score = {"intent_correct": 0, "intent_judged": 0, "conflict_correct": 0, "conflict_judged": 0}
    rec = result.recorder
    if rec is None or len(rec) == 0:
        return score
    heading_changes = []  # (t, goal index or None)
    for t, name, detail in result.partner_events:
        if name in ("lead", "goal_swap"):
            digits = [int(tok[1:]) - 1 for tok in detail.replace(",", " ").split() if tok[:1] == "g" and tok[1:].isdigit()]
            if digits:
                heading_changes.append((t, digits[0]))
        elif name in ("follow", "help"):
            heading_changes.append((t, None))
    if not heading_changes:
        return score
    t = rec.column("t")
    intent = rec.column("intent")
    start = result.end.grasp_t or 0.0
    heading = np.full(len(t), -2.0)  # -2: not leading
    for when, goal in sorted(heading_changes):
        heading[t >= when] = -2.0 if goal is None else goal
    judged = (t >= start) & (heading >= 0) & (intent >= 0)
    read, truth = intent[judged], heading[judged]
    score["intent_correct"], score["intent_judged"] = int(np.sum(read == truth)), int(read.size)
    if robot_goal is not None:
        score["conflict_correct"] = int(np.sum((read != robot_goal) == (truth != robot_goal)))
        score["conflict_judged"] = int(read.size)
    return score


def trial_row(task: Task, result) -> dict:
    """A finished trial's row: what the plan fixed (the task's fields), then its judged outcome and the
    recogniser's scores, or the error it raised (a trial that raises is a result too; the study goes on)."""
    row = task.to_dict()
    if isinstance(result, SourceError):
        row["error"] = str(result)
    elif isinstance(result, Exception):
        row["error"] = f"{type(result).__name__}: {result}"
    else:
        row.update({k: v for k, v in summarise(result).to_dict().items() if k not in row})  # the task's role stays
        row.update(intent_accuracy(result, None if task.robot_goal is None else int(task.robot_goal[1:]) - 1))
        row["error"] = None
    return row


def run_tasks(study_text: str, study_path: str, tasks: list[dict], emit=None) -> list[dict]:
    """Trials of a study, run together in lock-step, as rows in the order given; `emit(row)`
    hears of each row as its trial ends. Picklable and self-contained: workers need only the
    text. A trial that cannot be built or raises is an error row; the others go on. A row does
    not depend on which tasks share the call."""
    config = parsed_study(study_text, study_path)
    specs = [Task(**{k: v for k, v in task.items() if k != "sweep"}, overrides=tuple(task["sweep"].items()))
             for task in tasks]
    rows: list = [None] * len(tasks)

    def done(i: int, result) -> None:
        rows[i] = row = trial_row(specs[i], result)
        if emit is not None:
            emit(row)

    trials, runnable = [], []
    for i, spec in enumerate(specs):
        try:
            trials.append(trial_config_from(config.trial_raw(spec), config.path))
            runnable.append(i)
        except Exception as exc:  # noqa: BLE001 - reported in its row
            done(i, exc)
    run_trials(trials, record=True, record_every=STUDY_RECORD_EVERY, on_result=lambda j, result: done(runnable[j], result))
    return rows


SHARE = 8 * BATCH  # trials per job at most: a worker's share, BATCH running at once, the next joining as they end


def batches(tasks: list, workers: int, largest: int = SHARE) -> list[list]:
    """Tasks cut into jobs, one share per worker (none larger than `largest`): a period of the
    engine costs the same for one trial as for hundreds until the batch's longest trial ends, so
    fewer, wider batches cost less; within a share, trials take the lanes others free
    (`run_trials`), so a worker's share ends with its last trial, not with a narrow last batch;
    the workers' shares are alike, and finish together."""
    if not tasks:
        return []
    size = min(largest, -(-len(tasks) // max(workers, 1)))
    return [tasks[i:i + size] for i in range(0, len(tasks), size)]


class Planned(Mapping):
    """Trial id -> what the plan fixed for it (its task's fields): what `check_log` holds each row
    to, so a row of another seed under the same id is refused. Made per row asked for, the plan
    read only as far as the rows reach. (A sweep's values are YAML's plain numbers, strings, lists
    and mappings, which equal what JSON gives back.)"""

    def __init__(self, config: StudyConfig):
        self.config = config

    def __getitem__(self, trial: str) -> dict:
        task = self.config.task_by_id(trial)
        if task is None:
            raise KeyError(trial)
        return task.to_dict()

    def __contains__(self, trial) -> bool:
        return isinstance(trial, str) and self.config.locate(trial) is not None

    def __iter__(self):
        return iter(self.config.task_ids())

    def __len__(self) -> int:
        return self.config.trial_count()


@dataclass
class Pending:
    """The trials still to run, in the study's order, planned as they are read."""

    config: StudyConfig
    done: frozenset  # ids with a verified row

    def __iter__(self):
        return (task for task in self.config.iter_tasks() if task.id not in self.done)

    def __len__(self) -> int:
        return self.config.trial_count() - len(self.done)


def _say(line: str) -> None:
    print(f"proactive study: {line}", file=sys.stderr)


@dataclass
class StudyRun:
    """One run of a study into `out`: `prepare`, `execute`, `finish`, then `close` (or use `with`).
    From `prepare` to `close` this process owns `out` (DIR/study.lock)."""

    config: StudyConfig
    out: Path
    workers: int = 1
    executor_kind: str = "process"
    scheduler: str | None = None
    resume: bool = False
    progress: bool = True
    say: Callable[[str], None] = _say  # one line to the user (damaged lines found, warnings)
    plant: str = "sim"  # whose trials the folder holds: "sim", or "ur" (robot sessions, runtime/study/session.py)

    def __post_init__(self):
        self._lock = FolderLock(self.out)
        self._executor: Executor | None = None  # made and started by `validate`
        self._figures: ReportFigures | None = None  # started by `validate`, or made by `finish`

    @functools.cached_property
    def inputs(self) -> Inputs:
        return inputs_of(self.config)

    def __enter__(self) -> StudyRun:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self._figures is not None:
            self._figures.close()
            self._figures = None
        if self._executor is not None:
            self._executor.close()
            self._executor = None
        self._lock.release()

    def validate(self) -> None:
        """Check everything the study will need, writing nothing: the executor and its worker
        count, the output folder, matplotlib (which every figure needs; the example ids were
        checked by `parse_study_config`), every robot role and grid point built, and last (it may
        wait) the Dask scheduler. Starts the figures' side process before any other worker."""
        if self.scheduler and self.executor_kind != "dask":
            raise StudyError(f"--scheduler is for --executor dask; the {self.executor_kind} executor has none")
        executor = make_executor(self.executor_kind, self.workers, self.scheduler, self.config.trial_count())
        if self.executor_kind == "process" and executor.workers > cpu_count():
            self.say(f"warning: {executor.workers} worker processes on {cpu_count()} CPUs; the trials will share them")
        self.check_out()
        if importlib.util.find_spec("matplotlib") is None:  # found, not imported: the side process imports it
            raise StudyError("the report's figures need matplotlib: pip install matplotlib")
        self.check_trials()
        keep_parsed(self.config)  # forked workers skip parsing it again
        self._start_figures()  # forked before the pool and the Dask client start threads here
        try:
            executor.start()
        except BaseException:
            self.close()
            raise
        self._executor = executor

    def _start_figures(self) -> None:
        if self._figures is None:
            self._figures = ReportFigures(self.config, self.out, beside=self.workers > 1)
            self._figures.start()

    def check_out(self) -> None:
        """`out` can become this study's folder without losing a file of the user's: it is new, or
        empty, or a study folder (a manifest, results); any other folder is refused, never written
        into, since the report's names (report.md, outcomes.png, ...) are ones a user might keep."""
        out = self.out
        if out.exists() and not out.is_dir():
            raise StudyError(f"--out {out} is not a directory")
        existing = next(p for p in (out, *out.absolute().parents) if p.exists())
        if not existing.is_dir() or not os.access(existing, os.W_OK | os.X_OK):
            raise StudyError(f"--out {out}: cannot create or write to {existing}")
        for name in (RESULTS, MANIFEST, REJECTED, LOCK):
            if (out / name).is_symlink() or (out / name).exists() and not (out / name).is_file():
                raise StudyError(f"--out {out}: {name} is not a file of this study's "
                                 "(a symlink, a folder or a device); remove it or choose another --out")
        if (out / RECORDINGS).is_symlink() or (out / RECORDINGS).exists() and not (out / RECORDINGS).is_dir():
            raise StudyError(f"--out {out}: {RECORDINGS} is not a folder of this study's (a symlink or a file); "
                             "remove it or choose another --out")
        if not out.is_dir():
            return
        theirs = sorted(p.name for p in out.iterdir() if p.name not in (LOCK, RESULTS + ".tmp"))
        if theirs and not (out / MANIFEST).exists() and not (out / RESULTS).exists():
            shown = ", ".join(theirs[:3]) + (f" and {len(theirs) - 3} more" if len(theirs) > 3 else "")
            raise StudyError(f"--out {out} holds files that are not a study's ({shown}); "
                             "choose a new or empty folder for the study")
        if not self.resume and ((out / MANIFEST).exists() or (out / RESULTS).exists()):
            raise StudyError(f"{out} already holds a study; pass --resume to continue it, or choose another --out")
        if self.resume and (out / MANIFEST).exists():
            self.check_inputs(self.inputs, "since this study started")
        self._check_inputs_outside(out)

    def _check_inputs_outside(self, out: Path) -> None:
        """No file the study reads is one it writes (a population saved as out/report.md, say)."""
        folder = out.resolve()
        written = {folder / name for name in (RESULTS, MANIFEST, REJECTED, LOCK, RESULTS + ".tmp", "report.md",
                                              "report.json", "outcomes.png", "dwell.png")}
        for path in (self.config.path, *self.config.dependency_files()):
            path = Path(path).resolve()
            if (path in written or path.parent == folder and path.name.startswith("example_")
                    or path.parent == folder / RECORDINGS):
                raise StudyError(f"--out {out}: {path} is an input of the study and one of the files it writes; "
                                 "choose another --out")

    def prepare(self) -> Pending:
        """Validate (if not done yet), take the directory, check and repair its results, write the
        manifest; return the tasks still to run."""
        if self._executor is None:
            self.validate()
        self.out.mkdir(parents=True, exist_ok=True)
        self._lock.acquire()
        try:
            return self._prepare_locked()
        except BaseException:
            self.close()
            raise

    def _prepare_locked(self) -> Pending:
        manifest_path = self.out / MANIFEST
        results = self.out / RESULTS
        manifest = {"study": self.config.name, "digest": self.inputs.digest, "trials": self.config.trial_count(),
                    "config": str(self.config.path), "inputs": self.inputs.to_dict()}
        if manifest_path.exists() or results.exists():
            if not self.resume:
                raise StudyError(f"{self.out} already holds a study; pass --resume to continue it, or choose another --out")
            self.check_inputs(self.inputs, "since this study started")
        check = check_log(results, Planned(self.config))
        self._tell_rejected(check)
        try:
            repair(self.out, check)
            write_atomic(manifest_path, json.dumps(manifest, indent=2) + "\n")  # a torn manifest would end the study
        except OSError as exc:  # the log is as it was, or wholly repaired (replaced by rename)
            raise StudyError(f"{exc.filename or self.out}: cannot write: {exc.strerror}") from None
        return Pending(self.config, frozenset(check.rows))

    def check_inputs(self, inputs: Inputs, when: str) -> None:
        """The manifest lists these inputs, or a StudyError naming what changed."""
        try:
            old = json.loads((self.out / MANIFEST).read_text())
        except FileNotFoundError:
            raise StudyError(f"{self.out} holds results but no {MANIFEST}; start a new --out") from None
        except ValueError:
            raise StudyError(f"{self.out / MANIFEST} is damaged; start a new --out") from None
        if isinstance(old, dict) and old.get("study") not in (None, self.config.name):
            raise StudyError(f"{self.out} holds the study {old['study']!r}, not {self.config.name!r}; choose another --out")
        if isinstance(old, dict) and old.get("plant", "sim") != self.plant:
            raise StudyError(f"{self.out} holds {'a robot' if old.get('plant') == 'ur' else 'a simulated'} study's "
                             f"trials; {'robot sessions' if self.plant == 'ur' else 'simulated trials'} go to "
                             "a folder of their own: choose another --out")
        change = inputs.changed_since(old.get("inputs") if isinstance(old, dict) else None, when)
        if change:
            raise StudyError(f"{change}; start a new --out")

    def _tell_rejected(self, check, shown: int = 10) -> None:
        results = self.out / RESULTS
        for r in check.rejected[:shown]:
            self.say(f"{results}:{r.line}: {r.reason}")
        if check.rejected:
            more = f" ({len(check.rejected) - shown} more not shown)" if len(check.rejected) > shown else ""
            self.say(f"{len(check.rejected)} damaged, duplicated or off-plan lines{more} moved to {self.out / REJECTED}; "
                     "trials without a verified row run again")

    def check_trials(self) -> None:
        """Build (not run) the first trial of every grid point and robot role: a runtime parameter
        the charts accept but the runtime cannot use (a filter cutoff above Nyquist, say) is one
        error at its line now, not an error row in every trial."""
        roles = {r["robot"] for r in self.config.roles if r["trials"] > 0}
        first = {}  # robot role -> its first trial (grid point 0), read only as far as every role has one
        for task in self.config.iter_tasks():
            first.setdefault(task.robot_role, task)
            if len(first) == len(roles):
                break
        for g, point in enumerate(self.config.grid()):
            for task in first.values():
                self._build_one(replace(task, id=f"{g:02d}{task.id[2:]}", grid=g, overrides=point))

    def _build_one(self, task: Task) -> None:
        try:
            _, _, _, plant, _ = build(trial_config_from(self.config.trial_raw(task), self.config.path))
        except SourceError:
            raise
        except Exception as exc:
            raise StudyError(f"trial {task.id} ({task.robot_role} robot) cannot be built: "
                             f"{type(exc).__name__}: {exc}") from None
        plant.close()

    def execute(self, pending: Pending | list[Task]) -> None:
        """Run the pending trials, a round of one share per worker at a time (`batches`), each
        round planned as it starts: a large study starts at once and plans while it runs."""
        if self._lock.fd is None:
            raise StudyError(f"{self.out}: `execute` needs `prepare` first (which takes the folder)")
        bar = Progress(self.config.trial_count(), f"study {self.config.name}", enabled=self.progress)
        bar.done = self.config.trial_count() - len(pending)
        bar.begin()
        try:
            results = Appender(self.out / RESULTS)
        except OSError as exc:
            raise StudyError(f"{self.out / RESULTS}: cannot open it to append: {exc.strerror}") from None
        try:
            tasks = iter(pending)
            while round_ := list(itertools.islice(tasks, self._executor.workers * SHARE)):
                self._run_round(round_, results, bar)
        except _Unwritten as exc:
            raise WriteRefused(f"{self.out / RESULTS}: cannot write a finished trial's row: {exc.args[0].strerror}; "
                             f"{self._kept()}; make room and continue with --resume") from None
        except BrokenProcessPool:  # a worker was killed (the OOM killer, kill -9): its trials run again on resume
            raise StudyError(f"a worker process died before its trials ended; {self._kept()}; "
                             "continue with --resume") from None
        finally:
            results.close()
            bar.close()

    def _run_round(self, pending: list[Task], results: Appender, bar: Progress) -> None:
        key = (self.config.text, str(self.config.path))
        shares = batches(pending, self._executor.workers)
        jobs = [(*key, [task.to_dict() for task in share]) for share in shares]
        share_of = {task.id: k for k, share in enumerate(shares) for task in share}
        unfinished = [len(share) for share in shares]

        def written(row: dict) -> None:  # each row the moment its trial ends
            try:
                results.append(row)
            except OSError as exc:  # a full disk, a quota: the rows before this one are whole and synced
                raise _Unwritten(exc) from None
            self._figures.written(row)
            share = share_of[row["id"]]
            unfinished[share] -= 1
            if not unfinished[share]:  # a worker is free: figures drawn now take no CPU from the trials
                self._figures.worker_free()
            bar.advance(failed=row.get("error") is not None)

        self._executor.run_emitting(run_tasks, jobs, written)

    def _kept(self) -> str:
        return f"{among(len(self.rows()), self.config.trial_count(), 'trial')} in {self.out / RESULTS}"

    def rows(self) -> list[dict]:
        """The verified rows of planned trials, one per trial, in the study's own order (not the
        order trials finished in)."""
        found = check_log(self.out / RESULTS, Planned(self.config)).rows
        # sorted by place, not by walking every planned id: a million-trial study stops in a blink
        return [found[trial] for trial in sorted(found, key=self.config.locate)]

    def verified_rows(self) -> list[dict]:
        """Every planned trial's row, exactly one each, or a StudyError: the report is built from
        nothing else."""
        tasks = self.config.tasks()
        check = check_log(self.out / RESULTS, Planned(self.config))
        missing = [task.id for task in tasks if task.id not in check.rows]
        if check.rejected or missing:
            raise StudyError(f"{self.out / RESULTS}: {len(check.rows)} of {len(tasks)} trials have a verified row"
                             + (f", {counted(len(check.rejected), 'line')} {'is' if len(check.rejected) == 1 else 'are'} "
                                f"damaged, duplicated or off-plan" if check.rejected else "")
                             + "; no report written; continue with --resume")
        return [check.rows[task.id] for task in tasks]

    def examples(self, rows: list[dict]) -> list[dict]:
        """Rows the report draws an example figure for (`figures.pick_examples`)."""
        return pick_examples(self.config, rows)

    def finish(self, compare: list[dict] | None = None) -> dict:
        """Write the report and its figures, once every trial has exactly one verified row. Where
        a side process draws them (`figures`), the example figures may be drawn already. `compare`:
        a simulated study's rows of the same plan, beside this study's figures (compare.py)."""

        rows = self.verified_rows()
        self._start_figures()
        self._figures.draw(rows)  # beside, while the inputs are checked; written only if they pass
        self.check_inputs(inputs_of(self.config), "while this study ran")  # every trial read them again
        try:
            plots = self._figures.write()
            return write_report(self.config, rows, self.out, plots, self.inputs.digest,
                                recordings=self._figures.recordings, compare=compare)
        except OSError as exc:
            raise WriteRefused(f"{exc.filename or self.out}: cannot write the report: {exc.strerror}; every trial's row "
                             f"is in {self.out / RESULTS}; make room and run again with --resume") from None
        except SideProcessError as exc:  # its text may be a traceback: its last line says what
            raise StudyError(f"the report's figures were not drawn: {str(exc).strip().splitlines()[-1]}; "
                             f"every trial's row is in {self.out / RESULTS}; run again with --resume") from None
