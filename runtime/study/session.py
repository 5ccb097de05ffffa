"""One subject's session of a study on the robot: the planned trials of the *same* study config as
the simulated study (same plan, seeds and order), run one at a time in real time.

A robot study's folder holds, besides the simulated study's files:

- `session.jsonl`, the session's whole story, append-only, every line checksummed and synced as
  `results.jsonl`'s are (`log.py`): each session's start (subject, host, hardware digest, who took
  part), each attempt at a trial as it starts and as it ends (its row), an interruption (a fault,
  Ctrl-C, or a session that died mid-trial, found on resume), each repeat, skip and invalid mark
  with its reason, practice trials, and the session's end;
- `results.jsonl`, as in a simulated study: one verified row per counted trial, so every reader of
  a study folder (the report, `export`, `replay`) reads a robot study as it reads a simulated one.
  A trial's row goes there once the experimenter moves on (starts the next card, skips it, quits):
  until then the last trial may still be marked invalid or repeated, and nothing is overwritten. A
  session that dies before that leaves the attempt in `session.jsonl`; the next session starts with
  it as its last trial.
- `recordings/<trial id>.mcap` for each attempt (`<trial id>.attempt<k>.mcap` after the first),
  practice trials included.

The session's logic knows no terminal and no robot: `Session.run` asks a `Console` for each key and
a `TrialRunner` for each trial, so the logic is tested without either (tests/study/test_session.py).
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from proactive_hri.config.errors import ProactiveError, WriteRefused

from .config import StudyConfig, Task
from .log import RESULTS, Appender, FolderLock, check_log, repair, seal
from ..files import write_atomic
from .runner import MANIFEST, Planned, StudyError, StudyRun

SESSION_LOG = "session.jsonl"
SESSION_REJECTED = "session.rejected.jsonl"
RECORDINGS = "recordings"
KEYS = ("start", "repeat", "skip", "invalid", "done", "quit")  # what the experimenter may do before a trial
# start: the card's trial; repeat: the last trial again; skip: not the card's trial; invalid: the last trial does
# not count (its card comes again); done: after the subject's last trial, it counts and the session ends.


class Interrupted(ProactiveError):
    """A trial stopped before its end (a robot fault, Ctrl-C): args[0] says why. `stop_session`: the session
    ends too (Ctrl-C, or any fault when nobody is there to decide)."""

    def __init__(self, reason: str, stop_session: bool = False):
        super().__init__(reason)
        self.reason, self.stop_session = reason, stop_session


@dataclass
class Choice:
    key: str  # one of KEYS
    reason: str = ""


class Console(Protocol):
    def card(self, card: dict) -> None:
        """Show the next trial's instruction card (`Session.card`)."""

    def choose(self, allowed: tuple[str, ...]) -> Choice:
        """The experimenter's key (repeat, skip and invalid with a reason)."""

    def tell(self, line: str) -> None:
        """One line to the experimenter."""


class TrialRunner(Protocol):
    def run(self, task: Task, recording: Path) -> tuple[dict, bool]:
        """Run `task` on the robot, its recording written to `recording`: (the row's judged fields, whether the
        recording was written), or `Interrupted`."""

    def where(self) -> dict:
        """Where the trials run: {"host": ..., "hardware": digest, "participant": "person" | "emulated"}."""


def file_digest(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


def now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


@dataclass
class Attempt:
    trial: str
    attempt: int
    row: dict | None = None  # the row its end gave; None: started, not ended


@dataclass
class History:
    """What `session.jsonl` and `results.jsonl` say has happened."""

    counted: dict[str, dict] = field(default_factory=dict)  # trial id -> its row in results.jsonl
    skipped: dict[str, str] = field(default_factory=dict)  # trial id -> the reason
    attempts: dict[str, int] = field(default_factory=dict)  # trial id -> attempts begun
    open: dict[str, Attempt] = field(default_factory=dict)  # trial id -> its attempt neither counted nor voided
    practised: dict[int, int] = field(default_factory=dict)  # subject -> practice trials run
    events: int = 0
    sessions: list[dict] = field(default_factory=list)

    def last(self, trials) -> Attempt | None:
        """The latest open attempt at one of `trials` (a session's own), if it ended."""
        mine = [a for t, a in self.open.items() if t in trials and a.row is not None]
        return mine[-1] if mine else None


# event -> its fields and their types; an event without them (a hand-made line with a good checksum) is not read
EVENT_FIELDS = {"begin": {"trial": str, "attempt": int}, "end": {"trial": str, "attempt": int, "row": dict},
                "interrupted": {"trial": str}, "repeat": {"trial": str}, "invalid": {"trial": str},
                "skip": {"trial": str, "reason": str}, "practice": {"subject": int}}


def malformed(event: dict) -> str | None:
    """Why a session.jsonl row cannot be read as its event, or None."""
    for name, kind in EVENT_FIELDS.get(event.get("event"), {}).items():
        value = event.get(name)
        if not isinstance(value, kind) or isinstance(value, bool):
            return f"event {event.get('event')!r} without a {kind.__name__} {name!r}"
    return None


def read_history(session_rows: list[dict], counted: dict[str, dict]) -> History:
    """The history of a folder's sessions; rows `malformed` finds are passed over (`Session.open` says so)."""
    h = History(counted=dict(counted))
    for event in session_rows:
        h.events += 1
        if malformed(event):
            continue
        kind, trial = event.get("event"), event.get("trial")
        if kind == "session":
            h.sessions.append({k: event.get(k) for k in ("subject", "start", "host", "hardware", "participant")})
        elif kind == "practice":
            h.practised[event["subject"]] = h.practised.get(event["subject"], 0) + 1
        elif kind == "begin":
            h.attempts[trial] = event["attempt"]
            h.open.pop(trial, None)
            h.open[trial] = Attempt(trial, event["attempt"])
        elif kind == "end":
            h.open[trial] = Attempt(trial, event["attempt"], event["row"])
        elif kind in ("interrupted", "repeat", "invalid"):
            h.open.pop(trial, None)
        elif kind == "skip":
            h.skipped[trial] = event["reason"]
    for trial in [t for t in h.open if t in h.counted]:
        del h.open[trial]  # moved on: its row is in results.jsonl
    return h


class Session:
    """Subject `subject`'s trials of `config` in `out`: `open`, `run`, `close` (or `with`)."""

    def __init__(self, config: StudyConfig, out: Path, subject: int, runner: TrialRunner, console: Console,
                 resume: bool = False, say=None):
        self.config, self.out, self.subject = config, Path(out), subject
        self.runner, self.console = runner, console
        self.study = StudyRun(config, self.out, resume=resume, progress=False, plant="ur",
                              **({"say": say} if say else {}))
        self._lock = FolderLock(self.out)
        self.tasks = config.subject_tasks(subject)
        self.started = now()
        self._log: Appender | None = None
        self._results: Appender | None = None
        self.history = History()

    def __enter__(self) -> Session:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        for appender in (self._log, self._results):
            if appender is not None:
                appender.close()
        self._log = self._results = None
        self._lock.release()

    # ---- the folder
    def open(self) -> None:
        """Check the folder (as a simulated study does), take it, repair both logs, write the manifest."""
        self.study.check_out()
        self.out.mkdir(parents=True, exist_ok=True)
        (self.out / RECORDINGS).mkdir(exist_ok=True)
        self._lock.acquire()
        try:
            self._open_locked()
        except BaseException:
            self.close()
            raise

    def _open_locked(self) -> None:
        manifest = self.out / MANIFEST
        if manifest.exists():
            self.study.check_inputs(self.study.inputs, "since this study started")
        results = check_log(self.out / RESULTS, Planned(self.config))
        session = check_log(self.out / SESSION_LOG)
        for check, name in ((results, RESULTS), (session, SESSION_LOG)):
            for r in check.rejected[:10]:
                self.study.say(f"{self.out / name}:{r.line}: {r.reason}")
        try:
            repair(self.out, results)
            repair(self.out, session, SESSION_LOG, SESSION_REJECTED)
            if not manifest.exists():
                write_atomic(manifest, json.dumps({
                    "study": self.config.name, "plant": "ur", "digest": self.study.inputs.digest,
                    "trials": self.config.trial_count(), "config": str(self.config.path),
                    "inputs": self.study.inputs.to_dict()}, indent=2) + "\n")
            self._log = Appender(self.out / SESSION_LOG)
            self._results = Appender(self.out / RESULTS)
        except OSError as exc:
            raise StudyError(f"{exc.filename or self.out}: cannot write: {exc.strerror}") from None
        for line, event in enumerate(session.rows.values(), start=1):
            why = malformed(event)
            if why:
                self.study.say(f"{self.out / SESSION_LOG}:{line}: {why}; passed over")
        self.history = read_history(list(session.rows.values()), results.rows)

    def _event(self, event: str, **fields) -> dict:
        row = {"id": f"event-{self.history.events + 1:06d}", "event": event, "t": now(), **fields}
        try:
            self._log.append(row)
        except OSError as exc:
            raise WriteRefused(f"{self.out / SESSION_LOG}: cannot write: {exc.strerror}; every finished trial is in "
                             f"{self.out}; make room and continue with --resume") from None
        self.history.events += 1
        return row

    # ---- what is left
    def pending(self) -> list[Task]:
        """The subject's trials still to run, in the plan's order (the last trial, if not moved on from, is
        not pending: it is done unless marked invalid or repeated)."""
        h = self.history
        return [t for t in self.tasks if t.id not in h.counted and t.id not in h.skipped and t.id not in h.open]

    def card(self, task: Task, practice: bool = False) -> dict:
        """What the console shows before a trial: the participant's instruction (goal and commitment, as the
        paper's participants were given them) and, for the experimenter, the robot's role and goal."""
        done = len([t for t in self.tasks if t.id in self.history.counted or t.id in self.history.skipped])
        return {"trial": task.id, "practice": practice, "subject": task.subject,
                "of": f"practice {task.index + 1} of {self.config.practice}" if practice
                else f"{done + 1} of {len(self.tasks)}",
                "commitment": task.human, "goal": task.human_goal, "robot_role": task.robot_role,
                "robot_goal": task.robot_goal, "attempt": self.history.attempts.get(task.id, 0) + 1}

    # ---- the session
    def run(self) -> str:
        """Run the session until its trials are done or the experimenter quits: "done", "quit", or "stopped"
        (a trial interrupted in a way that ends the session)."""
        where = self.runner.where()
        self._event("session", subject=self.subject, start=self.started, **where)
        h = self.history
        for died in [a for a in h.open.values() if a.row is None]:  # began, never ended: the process died mid-trial
            self._event("interrupted", trial=died.trial, attempt=died.attempt,
                        reason="the session ended mid-trial (the process was killed)")
            del h.open[died.trial]
        own = {t.id for t in self.tasks}
        try:
            for task in self.config.practice_tasks(self.subject)[h.practised.get(self.subject, 0):]:
                self.console.card(self.card(task, practice=True))
                choice = self.console.choose(("start", "quit"))
                if choice.key == "quit":
                    return self._end("quit")
                if self._practice(task) == "stopped":
                    return self._end("stopped")
            while True:
                pending = self.pending()
                last = h.last(own)
                if not pending and last is None:
                    return self._end("done")
                allowed = tuple(k for k in KEYS if (k not in ("start", "skip") or pending)
                                and (k not in ("repeat", "invalid") or last is not None) and (k != "done" or not pending))
                if pending:
                    self.console.card(self.card(pending[0]))
                else:
                    self.console.tell(f"every trial of subject {self.subject} has run; the last, {last.trial}, "
                                      "may still be marked invalid or repeated")
                choice = self.console.choose(allowed)
                if choice.key in ("quit", "done"):
                    return self._end(choice.key)
                if choice.key in ("repeat", "invalid"):
                    self._event(choice.key, trial=last.trial, attempt=last.attempt, reason=choice.reason)
                    del h.open[last.trial]
                    if choice.key == "invalid":
                        continue  # its card comes up again: it is the first trial not done
                    task = next(t for t in self.tasks if t.id == last.trial)
                elif choice.key == "skip":
                    self._move_on()
                    self._event("skip", trial=pending[0].id, reason=choice.reason)
                    h.skipped[pending[0].id] = choice.reason
                    continue
                else:
                    self._move_on()
                    task = pending[0]
                if self._attempt(task) == "stopped":
                    return self._end("stopped")
        except KeyboardInterrupt:  # at the console, between trials: the last trial stays open to a mark
            self._event("quit", reason="Ctrl-C at the console")
            raise

    def _end(self, how: str) -> str:
        if how != "stopped":
            self._move_on()
        self._event("quit" if how == "quit" else "stop" if how == "stopped" else "done", subject=self.subject)
        return how

    def _move_on(self) -> None:
        """The last trial counts: its row goes to results.jsonl."""
        last = self.history.last({t.id for t in self.tasks})
        if last is None:
            return
        try:
            self._results.append(last.row)
        except OSError as exc:
            raise WriteRefused(f"{self.out / RESULTS}: cannot write trial {last.trial}'s row: {exc.strerror}; it is in "
                             f"{self.out / SESSION_LOG}; make room and continue with --resume") from None
        self.history.counted[last.trial] = last.row
        del self.history.open[last.trial]

    def _recording(self, trial: str, attempt: int) -> Path:
        return self.out / RECORDINGS / (f"{trial}.mcap" if attempt == 1 else f"{trial}.attempt{attempt}.mcap")

    def _attempt(self, task: Task) -> str:
        h = self.history
        attempt = h.attempts.get(task.id, 0) + 1
        h.attempts[task.id] = attempt
        self._event("begin", trial=task.id, attempt=attempt)
        h.open[task.id] = Attempt(task.id, attempt)
        recording = self._recording(task.id, attempt)
        try:
            fields, recorded = self.runner.run(task, recording)
        except KeyboardInterrupt:  # the runner stopped the arm; the session ends, the trial runs again on resume
            self._event("interrupted", trial=task.id, attempt=attempt, reason="Ctrl-C")
            del h.open[task.id]
            raise
        except Interrupted as stop:
            self._event("interrupted", trial=task.id, attempt=attempt, reason=stop.reason)
            del h.open[task.id]
            self.console.tell(f"trial {task.id} interrupted: {stop.reason}; it runs again when started")
            return "stopped" if stop.stop_session else "interrupted"
        row = {**task.to_dict(), **{k: v for k, v in fields.items() if k not in task.to_dict()},
               "plant": "ur", **self.runner.where(), "session": self.started, "attempt": attempt,
               "recording": str(recording.relative_to(self.out)) if recorded else None}
        row = seal(row)
        self._event("end", trial=task.id, attempt=attempt, row=row)
        h.open[task.id] = Attempt(task.id, attempt, row)
        self.console.tell(f"trial {task.id}: {row.get('outcome')} ({row.get('class') or row.get('reason')}), "
                          f"tray on {row.get('tray_goal') or 'no goal site'}")
        return "ended"

    def _practice(self, task: Task) -> str:
        recording = self.out / RECORDINGS / f"{task.id}.mcap"
        n = 1
        while recording.exists():  # a practice trial interrupted and run again: nothing is overwritten
            n += 1
            recording = self.out / RECORDINGS / f"{task.id}.attempt{n}.mcap"
        try:
            fields, recorded = self.runner.run(task, recording)
        except Interrupted as stop:
            self._event("interrupted", trial=task.id, attempt=n, reason=stop.reason, practice=True)
            return "stopped" if stop.stop_session else "interrupted"
        self._event("practice", subject=self.subject, trial=task.id, task=task.to_dict(),
                    outcome=fields.get("outcome"), recording=str(recording.relative_to(self.out)) if recorded else None)
        self.history.practised[self.subject] = self.history.practised.get(self.subject, 0) + 1
        return "ended"

    # ---- after the session
    def summary(self) -> dict:
        """What the folder holds now, for the report's head (`report.write_report`'s `session`)."""
        h = self.history
        sessions = [s for s in h.sessions] + [{"subject": self.subject, "start": self.started, **self.runner.where()}]
        return {"plant": "ur", "planned": self.config.trial_count(), "done": len(h.counted) + len(h.skipped),
                "skipped": [{"id": t, "reason": r} for t, r in sorted(h.skipped.items())], "sessions": sessions}

    def rows(self) -> list[dict]:
        """The counted rows, in the plan's order."""
        return [self.history.counted[t] for t in self.config.task_ids() if t in self.history.counted]
