"""The trial a recording was, rebuilt from its config record: the same config, the recorded charts'
own texts (not whatever the files say now), the seed, and the chart and overrides a replay asks for.

The recorded charts are written, each by its file name, into a scratch folder the replay owns, so a
chart edited since the trial still replays as it ran; `uses:` and `include:` by name find their
recorded neighbours there first.
"""

from __future__ import annotations

import json
import re
from dataclasses import replace
from pathlib import Path

from proactive_hri.config import fields
from proactive_hri.config.source import LocDict, SourceError, Where, parse_yaml

from ..charts import load as load_chart
from ..charts import resolve as resolve_chart
from ..config import TrialConfig, copy_located, trial_config_from
from ..schemas import DOTTED, TRIAL
from .recorded import Recorded, ReplayError


def parse_overrides(items) -> LocDict:
    """`--overrides K=V ...`: V read as YAML (`20`, `{weak: 1.0}`); each located at its flag, so a
    chart's complaint about it names the flag."""
    out = LocDict()
    out.where = Where("--overrides", 1, 1)
    out.key_where = {}
    for item in items or ():
        key, sep, text = str(item).partition("=")
        if not sep or not re.fullmatch(DOTTED, key):
            late = " (RECORDING goes before --overrides, which takes every word after it)" if not sep and (
                Path(str(item)).suffix or Path(str(item)).exists()) else ""
            raise ReplayError(f"--overrides {item}: expected PARAMETER=VALUE (a parameter such as F_abort or "
                              f"common.F_C, then =, then its value){late}")
        try:
            value = parse_yaml(text, f"--overrides {key}")
        except SourceError as exc:
            raise ReplayError(f"--overrides {item}: {exc.message}") from None
        if value is None:
            raise ReplayError(f"--overrides {item}: no value after '='")
        out[key] = value
        out.key_where[key] = Where(f"--overrides {item}", 1, 1)
    return out


def recorded_charts(recorded: Recorded, folder: Path) -> Path:
    """Write the recorded chart files into `folder`; the path of the trial's own chart there."""
    meta = recorded.config
    try:
        charts = json.loads(meta.get("charts") or "{}")
    except ValueError:
        raise ReplayError(f"{recorded.path}: its config record's charts are not JSON") from None
    main = meta.get("chart_file")
    if not charts or not main:
        raise ReplayError(f"{recorded.path}: its config record holds no chart files; replay it with --behaviour CHART")
    written: dict[str, str] = {}
    for file, entry in charts.items():
        name = Path(file).name
        if entry.get("text") is None:
            raise ReplayError(f"{recorded.path}: the chart file {file} could not be read when the trial was recorded; "
                              "replay it with --behaviour CHART")
        if name in written and written[name] != file:
            raise ReplayError(f"{recorded.path}: two recorded charts share the name {name} ({written[name]}, {file}); "
                              "replay it with --behaviour CHART")
        written[name] = file
        (folder / name).write_bytes(entry["text"].encode("utf-8"))
    if Path(main).name not in written:
        raise ReplayError(f"{recorded.path}: the trial's chart {main} is not among its recorded charts")
    return folder / Path(main).name


def recorded_raw(recorded: Recorded) -> tuple[LocDict, Path]:
    """The recorded trial config as the located reader reads it, and the path it was read from."""
    meta = recorded.config
    text, name = meta.get("config_text"), meta.get("config_file") or f"{recorded.path}:config"
    if not text:
        raise ReplayError(f"{recorded.path}: its config record holds no trial config text")
    raw = parse_yaml(text, name)
    if isinstance(raw, LocDict) and "study" in raw:
        return _study_trial(recorded, text, Path(name)), Path(name)
    if not isinstance(raw, LocDict):
        raise ReplayError(f"{recorded.path}: its recorded trial config is not a mapping")
    fields.require(TRIAL, raw)
    return raw, Path(name)


def _study_trial(recorded: Recorded, text: str, path: Path) -> LocDict:
    """The trial config of a study's trial (its recording holds the study's text): planned again from
    the study, found by the trial's name (`<study>-<id>`)."""
    from ..study.config import parse_study_config  # the study layer only for a study's trial

    study = parse_study_config(text, path)
    name = recorded.config.get("trial", "")
    task = study.task_by_id(name[len(study.name) + 1:]) if name.startswith(f"{study.name}-") else None
    if task is None:
        raise ReplayError(f"{recorded.path}: recorded from the study {path}, which plans no trial {name!r}")
    return study.trial_raw(task)


def _json(recorded: Recorded, key: str):
    try:
        return json.loads(recorded.config[key])
    except (KeyError, ValueError):
        return None


def as_ran(recorded: Recorded, config: TrialConfig) -> TrialConfig:
    """The config as the trial ran it, where the config record says so and the file's text may not: a
    `--seed` given on the command line, overrides a caller added, the robot's goal, the time limit,
    the partner's kind, commitment and goal."""
    meta = recorded.config
    changes = {}
    if meta.get("seed", "").isdigit():
        changes["seed"] = int(meta["seed"])
    if "robot_goal" in meta:
        changes["robot_goal"] = meta["robot_goal"] or None
    try:
        changes["duration"] = float(meta["duration_limit_s"])
    except (KeyError, ValueError):
        pass
    ran = _json(recorded, "overrides")
    if isinstance(ran, dict):
        merged = LocDict()
        merged.where = config.overrides.where
        merged.key_where = {k: config.overrides.at(k) for k in ran}  # positions where the file has them
        merged.update(ran)
        changes["overrides"] = merged
    partner = _json(recorded, "partner")
    if isinstance(partner, dict) and config.partner is not None:
        changes["partner"] = {**config.partner, **{k: partner[k] for k in ("kind", "commitment", "goal", "subject")
                                                   if k in partner}}
    return replace(config, **changes)


def _goal(value, config: TrialConfig) -> str:
    goals = len(dict(config.goals).get("angles_deg", (-40, 0, 40)))
    if not (isinstance(value, str) and re.fullmatch(r"g[1-9][0-9]*", value) and int(value[1:]) <= goals):
        raise ReplayError(f"--overrides robot_goal={value}: needs a goal of the trial's layout, g1 to g{goals}")
    return value


def needs_goal(path: Path, search) -> bool:
    try:
        param = load_chart(path, require_bound=False, search=search).params.get("robot_goal")
    except SourceError:
        return False  # let the real load say what is wrong, at its line
    return param is not None and param.value is None


def _declares(path: Path, name: str, search) -> bool:
    try:
        return name in load_chart(path, require_bound=False, search=search).params
    except SourceError:
        return True  # let the real load say what is wrong, at its line


def replay_config(recorded: Recorded, folder: Path, behaviour: str | None = None, overrides: LocDict | None = None,
                  sensor_rate: float = 200.0, config: TrialConfig | None = None) -> tuple[TrialConfig, TrialConfig]:
    """(the config `build` makes the replay's runtime from, the config the outcome is judged by).

    The first runs no partner on a simulated tray whose sensor rate is the recording's (the plant is
    replaced by the playback before the loop runs; only its filter design is kept); the second is
    the trial as it ran, partner and all. `config`: the trial's config when the caller has it (a
    study's trial); otherwise it is rebuilt from the recording, on its recorded charts."""
    if config is None:
        raw, path = recorded_raw(recorded)
        raw = copy_located(raw)
        raw.pop("charts", None)  # the recorded charts, or the one asked for, stand in for the folders
        if behaviour is None:
            raw["behaviour"] = str(recorded_charts(recorded, folder).resolve())
        config = as_ran(recorded, trial_config_from(raw, path))
    if behaviour is not None:
        try:
            chart = resolve_chart(behaviour, Path.cwd())
        except LookupError as exc:
            raise ReplayError(f"--behaviour {behaviour}: {exc.args[0]}") from None
        config = replace(config, behaviour_path=chart, search=config.search)
        if config.robot_goal is not None and not _declares(chart, "robot_goal", config.search):
            config = replace(config, robot_goal=None)  # a chart without a goal of its own (the follower)
    merged = copy_located(config.overrides)
    for key, value in (overrides or {}).items():
        if key == "robot_goal":  # the trial's robot goal, as a trial config's `robot_goal:` gives it
            config = replace(config, robot_goal=_goal(value, config))
            continue
        merged[key] = value
        merged.key_where[key] = overrides.at(key)
    if behaviour is not None and config.robot_goal is None and needs_goal(config.behaviour_path, config.search):
        raise ReplayError(f"--behaviour {behaviour}: the chart needs a robot goal and the recorded trial had none "
                          "(its robot had no goal of its own): give one, --overrides robot_goal=g1")
    judged = config
    tray = {"sensor_rate": float(sensor_rate)}
    build_config = replace(config, overrides=merged, partner=None, plant={"kind": "sim", "tray": tray})
    return build_config, replace(judged, overrides=merged)
