"""Trial configs: read, check and resolve, with errors that name the file, line and key.

A trial config names the behaviour, the robot's goal, parameter overrides, the goal layout, the
plant, the partner, the seed and the time limit (README, "A trial config"). Its declaration
(`runtime/schemas.py`, TRIAL) checks every key, type and bound first; this module resolves what
the values name: the behaviour's chart (along the search path of `charts.py`), and goals against
the trial's own layout.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from pathlib import Path

from proactive_hri.plant.goals import GoalLayout
from proactive_hri.config import fields
from proactive_hri.config.source import LocDict, SourceError, Where, load_yaml

from .charts import resolve as resolve_chart
from .charts import search_path
from .schemas import TRIAL

DEFAULT_ANGLES = GoalLayout.angles_deg  # the paper's three goals when a config gives none


class ConfigError(SourceError):
    """A trial or study config that cannot be used."""


def unknown_key_error(key, allowed, where: Where, context: str) -> ConfigError:
    close = difflib.get_close_matches(str(key), [str(k) for k in allowed], n=1)
    hint = f"did you mean {close[0]!r}?" if close else f"expected one of: {', '.join(sorted(map(str, allowed)))}"
    return ConfigError(f"unknown key {key!r} in {context}", where, key=str(key), hint=hint)


def copy_located(mapping: LocDict) -> LocDict:
    """A shallow copy that keeps the positions (so adding keys never changes the original)."""
    copy = LocDict(mapping)
    copy.where = mapping.where
    copy.key_where = dict(mapping.key_where)
    return copy


@dataclass
class TrialConfig:
    path: Path
    raw: LocDict
    name: str
    behaviour_path: Path
    search: tuple = ()  # where the chart's `uses`/`include` look after its own folder (charts.py)
    robot_goal: object = None
    overrides: LocDict = field(default_factory=LocDict)
    goals: dict = field(default_factory=dict)
    plant: dict = field(default_factory=lambda: {"kind": "sim"})
    partner: dict | None = None
    seed: int = 0
    duration: float = 30.0

    def where(self, *keys) -> Where:
        """Position of a (nested) key, as deep as the file has it."""
        node, where = self.raw, self.raw.where
        for key in keys:
            if isinstance(node, LocDict) and key in node:
                where = node.at(key)
                node = node[key]
            else:
                break
        return where


def _located(mapping: dict, parent: LocDict) -> LocDict:
    """A plain mapping given positions: those of `parent` (for mappings built in code)."""
    out = LocDict(mapping)
    out.where = parent.at("overrides")
    out.key_where = {}
    return out


def resolve_behaviour(name: str, relative_to: Path, search=None) -> Path:
    """A behaviour's chart, found by the one chart resolver (`charts.resolve`)."""
    return resolve_chart(name, relative_to, search)


def chart_search(raw: LocDict, path: Path) -> tuple[Path, ...]:
    """The search path of a trial or study config: its `charts:` folders (each must exist), then the defaults."""
    charts = raw.get("charts") or []
    for i, folder in enumerate(charts):
        if not (path.parent / Path(str(folder)).expanduser()).is_dir():
            where = charts.at(i) if hasattr(charts, "at") else raw.at("charts")
            raise ConfigError(f"charts[{i}]: {folder} is not a folder (relative to {path.parent})", where,
                              key=f"charts[{i}]")
    return search_path(path, charts)


def load_trial_config(path: str | Path, overrides: dict | None = None) -> TrialConfig:
    """Read and check a trial config; `overrides` (top-level keys, e.g. a `--seed`) replace the file's values."""
    path = Path(path)
    raw = load_yaml(path)
    if not isinstance(raw, LocDict):
        raise ConfigError("a trial config must be a mapping of keys to values", Where(str(path), 1, 1))
    if overrides:
        raw = copy_located(raw)
        raw.update(overrides)
    fields.require(TRIAL, raw)
    return trial_config_from(raw, path)


def goal_index(name, layout_goals: int, where: Where, key: str) -> int:
    """`g2` -> 1, checked against the number of goals of the trial's layout."""
    index = int(str(name)[1:]) - 1
    if index >= layout_goals:
        raise ConfigError(f"{key}: {name} is not a goal of this layout (it has g1 to g{layout_goals})", where, key=key)
    return index


def trial_config_from(raw: LocDict, path: Path) -> TrialConfig:
    """A checked trial config (a file that passed TRIAL, or a study's trial) resolved; `path` locates relative files."""
    raw = copy_located(raw)
    search = chart_search(raw, path)
    try:
        behaviour_path = resolve_behaviour(raw["behaviour"], path.parent, search)
    except LookupError as exc:
        raise ConfigError(str(exc.args[0]), raw.at("behaviour"), key="behaviour") from None
    config = TrialConfig(path=path, raw=raw, name=str(raw.get("trial", path.stem)), behaviour_path=behaviour_path,
                         search=search)
    overrides = raw.get("overrides")
    config.overrides = copy_located(overrides) if isinstance(overrides, LocDict) else _located(overrides or {}, raw)
    config.goals = dict(raw.get("goals") or {})
    n_goals = len(config.goals.get("angles_deg", DEFAULT_ANGLES))
    config.robot_goal = raw.get("robot_goal")
    if config.robot_goal is not None:
        goal_index(config.robot_goal, n_goals, raw.at("robot_goal"), "robot_goal")
    config.plant = dict(raw.get("plant") or {"kind": "sim"})
    config.partner = dict(raw["partner"]) if raw.get("partner") else None
    if config.partner and config.partner.get("goal") is not None:
        partner = raw["partner"]
        goal_index(config.partner["goal"], n_goals, partner.at("goal") if isinstance(partner, LocDict) else raw.at("partner"),
                   "partner.goal")
    config.seed = raw.get("seed", 0)
    config.duration = float((raw.get("limits") or {}).get("duration", config.duration))
    return config
