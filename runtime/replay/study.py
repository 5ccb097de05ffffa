"""A study folder replayed through another chart or parameters: which trials would have decided
otherwise, per role and pairing, and where.

Every verified row of `DIR/results.jsonl` is replayed from its trial's recording: the one its row
names (a robot session's), else `DIR/recordings/<trial id>.mcap` where there is one (a simulated
study keeps its examples'), else -- a simulated trial -- the trial run again from the plan,
recorded every period (a trial is deterministic by its seed; its outcome is checked against its
row). Each trial's config is the study's (`trial_raw`), its files checked by the study's digest.
"""

from __future__ import annotations

import json
import statistics
import tempfile
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from proactive_hri.statecharts.search import charts_in
from proactive_hri.config.source import LocDict, SourceError
from proactive_hri.config.wording import counted

from ..charts import load as load_chart
from ..charts import resolve as resolve_chart
from ..config import trial_config_from
from ..recording.metadata import trial_record
from ..study.config import load_study_config
from ..study.inputs import inputs_of
from ..study.log import RESULTS, LogError, check_log
from ..trial import run_trials
from .driver import LIMIT, config_rate, prepare, run_replay
from .rebuild import needs_goal
from .recorded import ReplayError, read

MANIFEST = "manifest.json"
RECORDINGS = "recordings"
_KEPT = ("id", "robot_role", "human", "robot_goal", "human_goal", "subject", "seed")


@dataclass
class FolderReplay:
    folder: Path
    behaviour: str | None
    overrides: dict
    rows: list = field(default_factory=list)  # per trial: the plan's fields, then the replay's summary (`replay`)
    source: str = "re-run"  # "recordings": replayed from DIR/recordings; "re-run": run again from the plan, recorded
    left_out: list = field(default_factory=list)  # trial ids the chart cannot stand in for (it needs a robot goal they had not)


def _study(folder: Path):
    """The study config the folder's manifest names (as written, beside the folder or in it), checked
    against the manifest's digest: a replay of a study whose files changed would replay other trials."""
    try:
        manifest = json.loads((folder / MANIFEST).read_text())
    except (OSError, ValueError):
        raise ReplayError(f"{folder}: not a study folder (no readable {MANIFEST}, no {RECORDINGS}/)") from None
    named = Path(str(manifest.get("config", "")))
    # As written (relative to where the study ran), then beside the folder and in it.
    path = next((p for p in (named, folder.parent / named, folder / named.name) if p.is_file()), None)
    if path is None:
        raise ReplayError(f"{folder}: its study config {named} is not found (looked as written, beside the folder "
                          "and in it)")
    config = load_study_config(path)
    digest = inputs_of(config).digest
    if manifest.get("digest") != digest:
        raise ReplayError(f"{folder}: the study's files changed since it ran (digest {digest}, the folder's "
                          f"{manifest.get('digest')}): its trials would not run again as they ran")
    return config


def _trial_config(study, trial_id: str):
    task = study.task_by_id(trial_id)
    if task is None:
        raise ReplayError(f"{study.path}: plans no trial {trial_id}")
    return task, trial_config_from(study.trial_raw(task), study.path)


def _charts_reached(path: Path, search) -> set[str]:
    """The names of the charts a chart file reaches: its own, its libraries', its included charts'."""
    specs, names = [load_chart(path, require_bound=False, search=search)], set()
    while specs:
        spec = specs.pop()
        names.add(spec.name)
        specs += list(spec.uses) + [inc.spec for inc in spec.includes()]
    return names


def _for_trial(overrides, behaviour, config):
    """The overrides that concern one trial of a folder: bare ones always, `chart.parameter` ones
    only where the trial's chart reaches that chart (`hard.ramp_up` leaves the soft trials alone)."""
    if not overrides:
        return overrides
    chart = resolve_chart(behaviour, Path.cwd()) if behaviour else config.behaviour_path
    try:
        reached = _charts_reached(chart, config.search)
    except SourceError:
        return overrides  # the replay's own load says what is wrong
    mine = LocDict({k: v for k, v in overrides.items() if "." not in str(k) or str(k).split(".")[0] in reached
                    or str(k).split(".")[0] not in _known_charts(config)})
    mine.where, mine.key_where = overrides.where, dict(overrides.key_where)
    return mine


def _known_charts(config) -> set[str]:
    """Chart names along the trial's search path: what a `name.` prefix may mean besides a table's entry."""

    return set(charts_in([config.behaviour_path.parent, *config.search]))


def _all_used(overrides, asked) -> None:
    for key in overrides or {}:
        if not any(key in mine for mine in asked):
            raise ReplayError(f"--overrides {key}: no trial of the folder runs a chart that reaches "
                              f"{str(key).split('.')[0]!r}")


def _row(task, row: dict | None, replay) -> dict:
    out = {k: (row or {}).get(k, getattr(task, k, None) if task is not None else None) for k in _KEPT}
    out.update(replay.summary())
    return out


def _is_chart(name: str) -> bool:
    try:
        resolve_chart(name, Path.cwd())
        return True
    except LookupError:
        return False  # the replay's own resolution says so, in one line


def _recording_of(folder: Path, row: dict) -> Path | None:
    """The recording of a row's trial: the one its row names (a robot session's), else
    `recordings/<id>.mcap` if there is one (a simulated study keeps its examples'), else None."""
    named = row.get("recording")
    if named:
        path = folder / str(named)
        if not path.is_file():
            raise ReplayError(f"{folder}: trial {row['id']}'s recording {named} is not there")
        return path
    path = folder / RECORDINGS / f"{row['id']}.mcap"
    return path if path.is_file() else None


def replay_folder(folder: Path, behaviour: str | None, overrides) -> FolderReplay:
    """Every verified trial of the folder replayed: from its recording where it has one, else run again
    from the plan (a simulated trial), recorded every period, and that recording replayed."""
    report = FolderReplay(folder, behaviour, {str(k): v for k, v in (overrides or {}).items()})
    study = _study(folder)
    try:
        check = check_log(folder / RESULTS)
    except LogError as exc:
        raise ReplayError(str(exc)) from None
    rows = [row for row in check.rows.values() if not row.get("error")]
    if not rows:
        raise ReplayError(f"{folder}: no verified trial rows in {RESULTS} to replay")
    planned = [_trial_config(study, row["id"]) for row in rows]
    if behaviour is not None:  # a chart that needs a robot goal cannot stand in for a robot that had none
        chart = resolve_chart(behaviour, Path.cwd()) if _is_chart(behaviour) else None
        keep = [i for i, (_, config) in enumerate(planned)
                if chart is None or config.robot_goal is not None or not needs_goal(chart, config.search)
                or "robot_goal" in (overrides or {})]
        report.left_out = [rows[i]["id"] for i in range(len(rows)) if i not in keep]
        rows, planned = [rows[i] for i in keep], [planned[i] for i in keep]
        if not rows:
            raise ReplayError(f"--behaviour {behaviour}: the chart needs a robot goal and no trial of {folder} "
                              "had one (give one, --overrides robot_goal=g1)")
    asked = [_for_trial(overrides, behaviour, config) for _, config in planned]
    _all_used(overrides, asked)
    for (_, config), mine in zip(planned, asked):  # the chart and overrides, checked on every trial before any runs
        prepare(None, behaviour, mine, config, config_rate(config))
    recordings = [_recording_of(folder, row) for row in rows]
    again = [i for i, (row, path) in enumerate(zip(rows, recordings)) if path is None]
    for i in again:
        if rows[i].get("plant", "sim") != "sim":
            raise ReplayError(f"{folder}: trial {rows[i]['id']} ran on the robot and left no recording to replay")

    # The scalar loop, recording every period: what a replay reads (the lock-step engine records no raw wrenches).
    results = dict(zip(again, run_trials([planned[i][1] for i in again], record=True, record_every=1,
                                         narrowest=10**9)))
    with tempfile.TemporaryDirectory(prefix="proactive-replay-") as scratch:
        for i, (row, (task, config), mine) in enumerate(zip(rows, planned, asked)):
            path = recordings[i]
            if path is None:
                path = Path(scratch) / f"{row['id']}.mcap"
                _write_again(folder, row, results[i], path)
            recorded = read(path)
            if recordings[i] is None:
                recorded.path = Path(f"{folder}/{row['id']}")  # what the user knows it by
            report.rows.append(_row(task, row, run_replay(recorded, behaviour, mine, config=config)))
            if recordings[i] is None:
                path.unlink()
    report.source = ("recordings" if not again else "re-run" if len(again) == len(rows) else "both")
    return report


def _write_again(folder: Path, row: dict, result, path: Path) -> None:
    """A trial run again, checked against its row, recorded to `path`."""
    if isinstance(result, BaseException):
        raise ReplayError(f"{folder}: trial {row['id']} does not run again: {result}")
    again = {k: result.summary().get(k) for k in ("outcome", "duration_s")}
    if again != {k: row.get(k) for k in again}:
        raise ReplayError(f"{folder}: trial {row['id']} ran again to {again}, its row says "
                          f"{ {k: row.get(k) for k in again} }: not the trial that ran")
    result.recorder.write(path, *trial_record(result))


def _changed(row: dict) -> bool:
    return row["replay"]["divergence"] is not None


def _outcome_changed(row: dict) -> bool:
    recorded = row["replay"]["recorded"] or {}
    return (recorded.get("outcome"), recorded.get("class")) != (row.get("outcome"), row.get("class"))


SOURCES = {"recordings": "from their recordings", "re-run": "each run again from its seed, recorded",
           "both": "from their recordings, the others run again from their seeds, recorded"}


def _where(d: dict) -> str:
    if d.get("on") == "F_ref" and d["recorded_state"] == d["replayed_state"]:
        return f"{d['recorded_state']}: F_ref"
    return f"{d['recorded_state'] or '(ended)'} -> {d['replayed_state'] or '(ended)'}"


def _goals(row: dict) -> str:
    """The pairing's goals: same, diff(erent), or - when the robot or the human has none."""
    robot, human = row.get("robot_goal"), row.get("human_goal")
    return "-" if robot is None or human is None else "same" if robot == human else "diff"


def table_lines(report: FolderReplay) -> list[str]:
    """The table: per robot role, human commitment and goals (same, different; - without a robot goal
    or a human one), the trials, how many decided otherwise, how
    many ended otherwise, when the first divergence came (median, s from the grasp) and where."""

    groups: dict = {}
    for row in report.rows:
        groups.setdefault((row.get("robot_role"), row.get("human"), _goals(row)), []).append(row)
    asked = (f"through {report.behaviour}" if report.behaviour else "through each trial's own chart") + (
        " with " + " ".join(f"{k}={json.dumps(v)}" for k, v in report.overrides.items()) if report.overrides else "")
    changed = sum(map(_changed, report.rows))
    lines = [f"{report.folder}: {counted(len(report.rows), 'trial')} replayed {asked} "
             f"({SOURCES[report.source]}); "
             f"{changed} would have decided differently",
             "",
             f"{'robot role':<12} {'human':<6} {'goals':<5} {'trials':>6} {'decided otherwise':>17} {'ended otherwise':>15} "
             f"{'F_ref otherwise':>15} {'diverged at (s)':>15}  where (recorded -> replay)"]
    for (role, human, goals), rows in sorted(groups.items(), key=lambda kv: tuple(map(str, kv[0]))):
        diverged = [r for r in rows if _changed(r)]
        times = [r["replay"]["divergence"]["t_s"] for r in diverged if r["replay"]["divergence"]]
        where = Counter(_where(r["replay"]["divergence"]) for r in diverged if r["replay"]["divergence"])
        said = ", ".join(f"{w} ({n})" for w, n in where.most_common(3)) or "-"
        at = f"{statistics.median(times):.2f}" if times else "-"
        forced = sum(1 for r in rows if (r["replay"]["first_difference"].get("Fref") or {}).get("period") is not None)
        lines.append(f"{str(role):<12} {str(human):<6} {goals:<5} {len(rows):>6} {len(diverged):>17} "
                     f"{sum(map(_outcome_changed, rows)):>15} {forced:>15} {at:>15}  {said}")
    if report.left_out:
        lines += ["", f"left out: {counted(len(report.left_out), 'trial')} whose robot had no goal of its own "
                      f"({', '.join(report.left_out[:5])}{', ...' if len(report.left_out) > 5 else ''}): "
                      f"{report.behaviour} needs one"]
    if changed:
        lines += ["", f"limit: {LIMIT}"]
    return lines

