"""The report's figures: which trials get an example figure, and drawing them beside the trials.

matplotlib's import and drawing cost a sixth of the paper study's CPU. With more than one worker, a
side process (`executors.SideProcess`), forked before the trials, imports matplotlib while they
start and draws each figure in a fork of its own, so figures run side by side. An example figure
is drawn once its trial's row is written and a trial worker has finished its share: the CPU that
worker no longer needs draws it while the last trials run. Only the outcome and dwell figures,
which need every row, are left for the end. The study process itself never imports matplotlib
then. Figures come back as PNG bytes and are written with the report, so a folder never holds
figures of a study that has not finished.

An example's trial, re-run to draw it, is recorded in full (every 500 Hz period, as `run --record`
writes it); its MCAP comes back with the PNG and is written with the report, to
`recordings/<trial id>.mcap`.
"""

from __future__ import annotations

import io
import tempfile
from pathlib import Path

from ..config import trial_config_from
from ..recording.metadata import trial_record
from ..trial import run_trial
from .config import StudyConfig, parsed_study
from .executors import SideProcess
from .log import seal
from ..files import write_atomic
from .report import ceilings_of, plain, point_label, summarise_rows
from . import splits


def pick_examples(config: StudyConfig, rows: list[dict]) -> list[dict]:
    """Rows to draw the paper's example figure for: the config's, else for each role with a
    robot goal the first trial where the human's goal differs from it (grid point 0)."""
    by_id = {r["id"]: r for r in rows}
    if config.examples:  # ids checked by `parse_study_config`; a trial that raised has nothing to draw
        return [by_id[i] for i in config.examples if not by_id[i].get("error")]
    picks = []
    for role in config.behaviours:
        for r in rows:
            if (r["grid"] == 0 and not r.get("error") and r["robot_role"] == role and r.get("robot_goal")
                    and r.get("human_goal") and r["robot_goal"] != r["human_goal"]):
                picks.append(r)
                break
    return picks


def expected_examples(config: StudyConfig) -> set[str]:
    """Ids `pick_examples` picks unless a trial ends in an error, known before any row: the
    config's, else each role's first trial with two different goals (grid point 0)."""
    if config.examples:
        return set(config.examples)
    first: dict[str, str] = {}
    can = {r["robot"] for r in config.roles  # roles that may draw two goals: the plan is read only until each has
           if r["trials"] and r["human"] != "none" and r["different_goals"] > 0 and config.takes_goal.get(r["robot"])}
    for t in config.iter_tasks():
        if t.grid > 0 or len(first) == len(can):
            break
        if t.robot_goal and t.human_goal and t.robot_goal != t.human_goal:
            first.setdefault(t.robot_role, t.id)
    return set(first.values())


def sweep_point(config: StudyConfig) -> str:
    """What a sweep's figures show, said in their titles: its first point (`sweep point common.F_C = 16`);
    "" for a study without a sweep."""
    grid = config.grid()
    return f"sweep point {point_label(dict(grid[0]))}" if len(grid) > 1 else ""


RECORDINGS = "recordings"  # the examples' recordings, a folder of the study's


def example_name(row: dict) -> str:
    return f"example_{row['robot_role']}_vs_{row['human']}_{row['id']}.png"


def recording_name(row: dict) -> str:
    """Where an example's recording goes, in the study's folder."""
    return f"{RECORDINGS}/{row['id']}.mcap"


def draw_figure(kind: str, *args) -> bytes | tuple[bytes, bytes]:
    """One figure of the report, as PNG bytes (picklable, for a worker process); an example's
    as (PNG bytes, the MCAP bytes of its trial's recording)."""
    from . import plots  # matplotlib, imported only by the process that draws

    png = io.BytesIO()
    if kind == "outcomes":
        summary, reference, point = args
        plots.outcomes_plot(summary, png, reference, point)
    elif kind == "splits":
        analyses, label, point = args
        plots.splits_plot(analyses, png, label, point)
    elif kind == "dwell":
        rows, reference, roles, point = args
        plots.dwell_plot(rows, png, reference, roles, point)
    else:
        study_text, study_path, row = args  # an example trial, re-run with every period recorded
        config = parsed_study(study_text, study_path)
        task = config.task_by_id(row["id"])
        result = run_trial(trial_config_from(config.trial_raw(task), config.path), record=True)
        plots.example_plot(result, row, png)
        with tempfile.TemporaryDirectory(prefix="proactive-example-") as scratch:  # the writer needs a file
            path = result.recorder.write(Path(scratch) / "trial.mcap", *trial_record(result))
            return png.getvalue(), path.read_bytes()
    return png.getvalue()


def _import_plots() -> None:
    from . import plots  # noqa: F401


class ReportFigures:
    """A study's figures into `out`: drawn in a side process (`beside`), else here, at the end.
    `start` before the trial pool; `written(row)` for each row as it is logged: an example's
    figure waits for `worker_free` (a trial worker's share is done), so that it takes a CPU the
    trials no longer need; `draw(rows)` once every row is verified, then `write`; `close` in any case."""

    def __init__(self, config: StudyConfig, out: Path, beside: bool):
        self.config, self.out = config, out
        self._side = SideProcess(warm=_import_plots) if beside else None
        self._expected = expected_examples(config)
        self._early: dict[str, dict] = {}  # example rows handed to the side process, by figure name
        self._waiting: list[str] = []  # of those, the ones not submitted yet
        self._free = False
        self._jobs: dict[str, tuple] = {}  # figure name: its job, started by `draw`
        self._keys: dict[str, tuple] = {}  # figure name: the key of its job in the side process
        self.recordings: list[str] = []  # the examples' recordings `write` wrote, in the report's order

    def start(self) -> None:
        if self._side is not None:
            self._side.start()

    def written(self, row: dict) -> None:
        if self._side is None or row["id"] not in self._expected:
            return
        logged = plain(seal(row))  # the row as results.jsonl holds it, which `draw` is given
        self._early[example_name(logged)] = logged
        self._waiting.append(example_name(logged))
        if self._free:
            self.worker_free()

    def worker_free(self) -> None:
        self._free = True
        for name in self._waiting:
            self._side.submit(("early", name), draw_figure, *self._example_job(self._early[name]))
        self._waiting.clear()

    def _example_job(self, row: dict) -> tuple:
        return ("example", self.config.text, str(self.config.path), row)

    def draw(self, rows: list[dict], examples: bool = True) -> None:
        """Start every figure not drawn yet, from the verified `rows` (beside, `write` waits for them);
        without `examples`, no example trial is re-run in simulation (a robot study's trials are the robot's)."""
        reference = plain(self.config.reference or {})
        first = [r for r in rows if r["grid"] == 0]
        point = sweep_point(self.config)
        summary = summarise_rows(first, list(self.config.behaviours))
        self._jobs = {"outcomes.png": ("outcomes", summary, reference, point),
                      "dwell.png": ("dwell", first, reference, list(summary["roles"]), point)}  # the report's order
        analyses = splits.splits(self.config, summarise_rows(first, list(self.config.behaviours),
                                                             ceilings_of(self.config)))
        if analyses:
            self._jobs["splits.png"] = ("splits", analyses, reference.get("label", "reference"), point)
        if examples:
            self._jobs.update((example_name(row), self._example_job(row)) for row in pick_examples(self.config, rows))
        if self._side is None:
            return
        self.worker_free()
        for name, job in self._jobs.items():
            early = self._early.get(name)
            self._keys[name] = ("early", name) if early is not None and job == self._example_job(early) else name
            if self._keys[name] == name:
                self._side.submit(name, draw_figure, *job)

    def write(self) -> list[str]:
        """The figures `draw` started, written, and the examples' recordings (`recordings`); the
        figures' paths in the report's order."""
        self.recordings = []
        for name, job in self._jobs.items():
            drawn = draw_figure(*job) if self._side is None else self._side.result(self._keys[name])
            png, recording = drawn if isinstance(drawn, tuple) else (drawn, None)
            write_atomic(self.out / name, png)
            if recording is not None:
                path = self.out / recording_name(job[-1])
                path.parent.mkdir(exist_ok=True)
                write_atomic(path, recording)
                self.recordings.append(str(path))
        return [str(self.out / name) for name in self._jobs]

    def close(self) -> None:
        if self._side is not None:
            self._side.close()
            self._side = None
