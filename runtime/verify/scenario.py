"""Scenarios: one drawn trial of a scenario space, its trial config, and running it.

A `Scenario` is everything a trial config says (robot goal, partner, tray, chart overrides, seed,
time limit). `ScenarioSpace` turns a properties file's `given:` into a hypothesis strategy of
scenarios; `trial_text` writes a scenario as an ordinary trial config, and `run_text` runs that
text through the same path as `proactive run` (the located reader, the TRIAL declaration,
`trial_config_from`, `run_trial`), so a written counterexample reproduces bit for bit.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

import yaml
from hypothesis import reject
from hypothesis import strategies as st

from proactive_hri.plant.humans.params import DECLARED
from proactive_hri.config import fields
from proactive_hri.config.source import LocDict, SourceError, Where, is_number, parse_yaml

from .. import charts
from ..config import ConfigError, trial_config_from
from ..files import versions
from ..partner_files import NEW_SUBJECTS, load_population, new_subject, population_reference
from ..property_schema import range_problems
from ..paths import specs_dir
from ..schemas import PROPERTIES, TRIAL
from ..trial import run_trial
from .signals import Trace, chart_shape

TRIALS = specs_dir() / "trials"
DEFAULT_SEEDS = (0, 2**16 - 1)
DEFAULT_DURATION = 30.0  # s, as a trial config's default
# No `$schema` path: the shipped schema lies wherever the package was installed (site-packages),
# so a path to it breaks once the file moves or proactive is reinstalled; the command is stable.
HEADER = "# a proactive trial config; its JSON Schema: proactive schema --kind trial\n# {doc}\n"


@dataclass
class Scenario:
    """One trial's scenario; `partner` is a trial config's `partner:` mapping (None: nobody)."""

    robot_goal: str | None = None
    partner: dict | None = None
    tray: dict = field(default_factory=dict)
    overrides: dict = field(default_factory=dict)
    seed: int = 0
    duration: float = DEFAULT_DURATION
    goals: dict | None = None

    def key(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)

    def trial(self, behaviour: str, name: str) -> dict:
        """The trial config, as the mapping a trial file holds."""
        out: dict = {"trial": name, "behaviour": behaviour}
        if self.robot_goal is not None:
            out["robot_goal"] = self.robot_goal
        if self.overrides:
            out["overrides"] = dict(self.overrides)
        if self.goals:
            out["goals"] = dict(self.goals)
        out["plant"] = {"kind": "sim", **({"tray": dict(self.tray)} if self.tray else {})}
        out["partner"] = dict(self.partner) if self.partner else {"kind": "none"}
        out["seed"] = self.seed
        out["limits"] = {"duration": self.duration}
        return out

    def describe(self) -> str:
        partner = self.partner or {"kind": "none"}
        who = partner["kind"] if partner["kind"] != "human" else \
            f"{partner.get('commitment')} human, goal {partner.get('goal', 'none')}, subject {partner.get('subject')}"
        extra = {**partner.get("parameters", {}), **self.overrides, **self.tray}
        return (f"robot goal {self.robot_goal or 'none'}, {who}" + (f", {extra}" if extra else "")
                + f", seed {self.seed}, {self.duration:g} s")


def trial_text(scenario: Scenario, behaviour: str, name: str, doc: str = "", at: Path | None = None) -> str:
    """The scenario as a trial config file proactive run reads (`at`: where it will be written)."""
    header = HEADER.format(doc=doc or name)
    return header + yaml.dump(scenario.trial(behaviour, name), Dumper=_DUMPER, sort_keys=False, default_flow_style=None,
                              width=120)


# libyaml's emitter where PyYAML has it: the same text as the Python one (the same representer), five times faster
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def run_text(text: str, path: Path, record: bool = True):
    """Run a trial config's text as `proactive run` runs the file at `path` (relative names resolve from there)."""
    raw = parse_yaml(text, str(path))
    fields.require(TRIAL, raw)
    return run_trial(trial_config_from(raw, path), record=record)


_CHARTS: dict = {}  # (path, search path) -> (the versions of the files it came from, the chart), this process's
CHARTS_KEPT = 16


def chart_spec(path: str):
    """A chart loaded once per search path and version of the files it came from (a file it came from
    edited: loaded again), its top-level parameters left unbound (the trial binds them); its
    `uses`/`include` found as every command finds them (`runtime/charts.py`)."""
    key = (str(path), charts.search_path())
    kept = _CHARTS.get(key)
    if kept is not None and versions(charts.chart_files(kept[1])) == kept[0]:
        return kept[1]
    spec = charts.load(key[0], require_bound=False, search=key[1])
    if len(_CHARTS) >= CHARTS_KEPT:
        _CHARTS.pop(next(iter(_CHARTS)))
    _CHARTS[key] = (versions(charts.chart_files(spec)), spec)
    return spec


def chart_path(chart: str | Path) -> Path:
    """A chart by name (`hard`: the current folder, PROACTIVE_CHARTS, the shipped behaviours) or a path to one."""
    return charts.resolve(str(chart), Path.cwd()).resolve()


def human_values(partner: dict | None, relative_to: Path) -> dict:
    """The subject's parameters as the trial's partner has them (population draw + replaced values)."""
    if not partner or partner.get("kind") != "human":
        return {}
    population = load_population(partner.get("population", "population"), relative_to, Where(str(relative_to), 1, 1))
    values = population.values(partner.get("subject", "typical"))
    values.update(partner.get("parameters") or {})
    return values


def run_scenario(scenario: Scenario, chart: str | Path = "hard", name: str = "scenario", at: Path | None = None) -> Trace:
    """Run one scenario against a chart (a shipped name or a path) and return its `Trace`.

    `at`: where the trial config would live (relative paths resolve from its folder; default: the cwd).
    """
    path = chart_path(chart)
    at = Path(at) if at is not None else Path.cwd() / f"{name}.yaml"
    behaviour = os.path.relpath(path, at.parent)
    result = run_text(trial_text(scenario, behaviour, name, at=at), at)
    return Trace(result, chart_shape(chart_spec(str(path))), human_values(scenario.partner, at.parent))


# ---------------------------------------------------------------- the scenario space


def _error(message: str, where: Where) -> SourceError:
    return SourceError(message, where)


def _where(mapping, key) -> Where:
    if isinstance(mapping, LocDict) and key in mapping:
        return mapping.value_at(key)
    return getattr(mapping, "where", None) or Where("<given>", 1, 1)  # a default: where its mapping is, if anywhere


def _values(value, what: str, where: Where, problems: list, numeric: bool = False, integer: bool = False):
    """A strategy for one declared value: fixed, `[lo, hi]` (numbers), a list or `{one_of: [...]}` (a choice).
    A distribution's support is searched, not its shape (hypothesis draws no distribution): a weighted
    choice is a choice, `{uniform: ...}` a range, a normal the range it is truncated to."""
    if isinstance(value, dict) and "one_of" in value:
        return st.sampled_from(list(value["one_of"]))
    if isinstance(value, dict):  # uniform or normal: checked by the declaration (property_schema.Distribution)
        value = list(value.get("uniform") or value["within"])
    if isinstance(value, list):
        if not numeric:
            return st.sampled_from(list(value))
        lo, hi = value
        if lo > hi:
            problems.append(_error(f"{what}: the range [{lo}, {hi}] is empty (low above high)", where))
            return st.just(lo)
        if integer or (isinstance(lo, int) and isinstance(hi, int) and integer is None):
            return st.integers(int(lo), int(hi))
        return st.floats(float(lo), float(hi), allow_nan=False, allow_infinity=False)
    return st.just(value)


class ScenarioSpace:
    """A properties file's `given:` (checked by its declaration) as a hypothesis strategy of `Scenario`s."""

    def __init__(self, given: dict | None, parameters: dict, where: Where):
        given = given if given is not None else LocDict()
        self.parameters = parameters
        self.problems: list[SourceError] = []
        self.given = given
        goals = given.get("goals") or {}
        self.n_goals = len(goals.get("angles_deg", (-40.0, 0.0, 40.0)))
        all_goals = [f"g{i + 1}" for i in range(self.n_goals)]
        self.goals = dict(goals) if goals else None
        if "robot_goal" in parameters:
            self.robot_goal = self._goal_choice(given, "robot_goal", all_goals)
        else:
            self.robot_goal = st.none()
            if "robot_goal" in given:
                self.problems.append(_error("given.robot_goal: the chart has no robot_goal parameter", given.at("robot_goal")))
        self.partner = self._partner(given.get("partner"), all_goals, where)
        tray = given.get("tray") or {}
        self.tray = st.fixed_dictionaries({k: _values(v, f"given.tray.{k}", _where(tray, k), self.problems, True)
                                           for k, v in tray.items()})
        self.overrides = st.fixed_dictionaries(self._overrides(given.get("overrides") or {}, parameters))
        self.seed = _values(given.get("seed", list(DEFAULT_SEEDS)), "given.seed", _where(given, "seed"), self.problems,
                            True, True)
        self.duration = _values(given.get("duration", DEFAULT_DURATION), "given.duration", _where(given, "duration"),
                                self.problems, True, False)

    def _goal_choice(self, mapping, key, all_goals):
        value = mapping.get(key, all_goals)
        where = _where(mapping, key)
        for goal in ([value] if isinstance(value, str) else value.get("one_of", []) if isinstance(value, dict) else value):
            if goal == "same":
                if "robot_goal" not in self.parameters:
                    self.problems.append(_error(f"{key}: `same` is the robot's goal, and this chart has none", where))
            elif int(goal[1:]) > self.n_goals:
                self.problems.append(_error(f"{key}: {goal} is not a goal of the layout (it has g1 to g{self.n_goals})",
                                            where))
        return _values(value, key, where, self.problems)

    def _partner(self, partner, all_goals, where):
        partner = partner if partner is not None else LocDict()
        kind = _values(partner.get("kind", "human"), "partner.kind", _where(partner, "kind"), self.problems)
        commitment = _values(partner.get("commitment", ["hard", "soft", "none"]), "partner.commitment",
                             _where(partner, "commitment"), self.problems)
        goal = self._goal_choice(partner, "goal", all_goals)
        subject = _values(partner.get("subject", "typical"), "partner.subject", _where(partner, "subject"), self.problems)
        population = partner.get("population", "population")
        folder = Path(where.file).parent if where is not None else Path.cwd()
        try:  # a missing or broken population file, named where `given:` names it
            load_population(str(population), folder, _where(partner, "population"), "given.partner.population")
        except SourceError as exc:
            self.problems.append(exc)
        params = partner.get("parameters") or {}
        drawn = {}
        for name, value in params.items():
            d = DECLARED[name]
            if isinstance(value, list) and value[0] == d.low and d.low_open:  # the declared bound is open
                drawn[name] = st.floats(d.low, float(value[1]), exclude_min=True)
            else:
                drawn[name] = _values(value, f"given.partner.parameters.{name}", _where(params, name), self.problems, True,
                                      False)
        parameters = st.fixed_dictionaries(drawn)

        @st.composite
        def partners(draw):
            if draw(kind) == "none":
                return {"kind": "none"}
            c = draw(commitment)
            out = {"kind": "human", "commitment": c}
            if c != "none":
                out["goal"] = draw(goal)
            out["population"] = population_reference(population, folder)  # the trial's config is written elsewhere
            out["subject"] = draw(subject)
            values = draw(parameters)
            if out["subject"] == "population":  # a new subject: its number searched, its values the population's
                drawn_subject = new_subject(population, folder, draw(st.integers(0, NEW_SUBJECTS - 1)))
                if drawn_subject is None:
                    reject()
                out["subject"], values = "typical", {**drawn_subject, **values}
            if values:
                out["parameters"] = values
            return out

        return partners()

    def _overrides(self, overrides, parameters) -> dict:
        out = {}
        for key, value in overrides.items():
            name = str(key).rsplit(".", 1)[-1]
            where = _where(overrides, key)
            if "." not in str(key) and name not in parameters:
                self.problems.append(_error(f"given.overrides.{key}: not a parameter of the chart", overrides.at(key)))
                continue
            current = parameters.get(name)
            numeric = isinstance(value, list) and len(value) == 2 and all(is_number(v) for v in value) or \
                isinstance(value, dict) and ("uniform" in value or "normal" in value)
            found = range_problems(value, where, f"given.overrides.{key}")
            if found:
                self.problems.extend(found)
                continue
            if isinstance(value, list) and not numeric:
                self.problems.append(_error(f"given.overrides.{key}: a range is [low, high] of numbers; "
                                            "a choice is {one_of: [...]}", where))
                continue
            out[key] = _values(value, f"given.overrides.{key}", where, self.problems, numeric,
                               isinstance(current, int) and not isinstance(current, bool))
        return out

    def strategy(self):
        @st.composite
        def scenario(draw):
            robot_goal = draw(self.robot_goal)
            partner = draw(self.partner)
            if partner.get("goal") == "same":
                partner["goal"] = robot_goal
            return Scenario(robot_goal, partner, draw(self.tray), draw(self.overrides), draw(self.seed),
                            draw(self.duration), self.goals)

        return scenario()


def scenarios(properties=None, **given) -> st.SearchStrategy:
    """A strategy of scenarios: of a loaded properties file's `given:` or, without one, of `given`
    written as a `given:` mapping (`scenarios(chart='hard', partner={'commitment': ['hard']})`)."""
    if properties is not None:
        return properties.space.strategy()
    chart = given.pop("chart", "hard")
    fields.require(PROPERTIES.fields["given"], given, Where("<scenarios>", 1, 1))
    spec = chart_spec(str(chart_path(chart)))
    space = ScenarioSpace(given, spec.parameters, Where("<scenarios>", 1, 1))
    if space.problems:
        raise ConfigError("; ".join(p.line() for p in space.problems))
    return space.strategy()
