"""Shrinking a failing trial config: `proactive verify CHART --shrink FILE`.

Hypothesis shrinks only what it generated itself: an explicit `@example` is run but never shrunk,
and its example database holds its own choice sequences, which no public API builds from a value.
So a failure found elsewhere -- a trial `verify --estimate --write` wrote, or any trial config whose
scenario lies in the properties' `given:` space -- is shrunk here, deterministically, over that same
space and in the order hypothesis prefers: the fields in the order the space draws them, each
toward its simplest value (a choice's first option, a range's value nearest zero, new subject 0 of
a population), a number by bisection between that value and the failing one, then to its
shortest decimal on the failing side. Every candidate is a trial, run and checked; it is kept when
the property still fails. The passes repeat until one changes nothing. Like hypothesis's, the
result is a local minimum: no one field can be made simpler and the trial still fail.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

from proactive_hri.config import fields
from proactive_hri.config.errors import ProactiveError
from proactive_hri.config.source import LocDict, SourceError, Where, is_number, load_yaml, shown
from proactive_hri.plant.humans.params import DECLARED

from ..config import trial_config_from
from ..schemas import TRIAL
from .properties import PropertyFile, Violation, check_trace
from .runner import PropertyResult, refused, trace_of, trial_name, write_counterexample
from ..partner_files import new_subject
from .sampling import TRIES, _shown
from .scenario import DEFAULT_DURATION, DEFAULT_SEEDS, Scenario, human_values, run_text
from .signals import Trace

PASSES = 8  # rounds over every field at most (each round only simplifies, so they end anyway)
BISECTIONS = 40  # halvings of a float's interval at most
RESOLUTION = 1024  # a float's bisection stops within 1/RESOLUTION of its range
DECIMALS = 6  # the most decimals a shrunk float is rounded to
SCENARIO_KEYS = ("trial", "doc", "behaviour", "robot_goal", "overrides", "goals", "plant", "partner", "seed", "limits")
PARTNER_KEYS = ("kind", "commitment", "goal", "population", "subject", "parameters")
SUBJECT_VALUES = ("partner", "subject values")  # a population's new subject: the values it was drawn with


class ShrinkError(ProactiveError):
    """The config's scenario and the file's own run disagree: a fault, not the user's input."""


@dataclass
class Slot:
    """One drawn field of `given:`: a choice among `options` (a fixed value is a choice of one), or
    a range [lo, hi] of numbers."""

    path: tuple
    value: object  # as `given:` states it
    where: Where
    options: list | None = None
    lo: float = 0.0
    hi: float = 0.0
    integer: bool = False
    open_low: bool = False

    def name(self) -> str:
        return ".".join(map(str, self.path))

    def holds(self, x) -> bool:
        if self.options is not None:
            return any(_same(x, o) for o in self.options)
        if not is_number(x) or self.integer and not isinstance(x, int):
            return False
        return (self.lo < x if self.open_low else self.lo <= x) and x <= self.hi

    def simplest(self):
        if self.options is not None:
            return self.options[0]
        target = min(max(0, self.lo), self.hi)
        return int(target) if self.integer else float(target)

    def outside(self, x, where: Where) -> SourceError:
        """`x`, the trial config's value at `where`, is not one of this field's."""
        stated = _shown(self.value) if isinstance(self.value, (list, dict)) else f"fixed at {self.value}"
        key = {"tray": "plant.tray", "duration": "limits.duration"}.get(self.path[0], self.path[0])
        return SourceError(f"{'.'.join(map(str, (key, *self.path[1:])))}: {shown(x)} lies outside the properties' given: space "
                           f"(given.{self.name()} is {stated}, at {self.where})", where)

    def shrink(self, current, fails):
        """The simplest value of this field at which `fails(value)` still holds, from `current`."""
        if self.options is not None:
            index = next(i for i, o in enumerate(self.options) if _same(current, o))
            return next((o for o in self.options[:index] if fails(o)), current)
        target = self.simplest()
        if current == target:
            return current
        exact = not (self.open_low and target == self.lo)  # an open low end is never a value
        if exact and fails(target):
            return target
        passing, failing = target, current
        if self.integer:
            while abs(failing - passing) > 1:
                middle = passing + (failing - passing) // 2
                if fails(middle):
                    failing = middle
                else:
                    passing = middle
            return failing
        for _ in range(BISECTIONS):
            if abs(failing - passing) <= (self.hi - self.lo) / RESOLUTION:
                break
            middle = (passing + failing) / 2
            if middle in (passing, failing):
                break
            if fails(middle):
                failing = middle
            else:
                passing = middle
        return _shortest(passing, failing, fails)


def _same(x, option) -> bool:
    """A value is an option: equal, and a YAML true is not the number 1."""
    return x is option if isinstance(x, bool) or isinstance(option, bool) else x == option


def _shortest(passing: float, failing: float, fails) -> float:
    """The number of fewest decimals strictly between `passing` and `failing` (toward `passing`) that fails."""
    up = failing > passing
    for k in range(DECIMALS + 1):
        step = 10.0 ** -k
        c = round((math.ceil(passing / step) if up else math.floor(passing / step)) * step, k)
        if c == passing:
            c = round(c + step if up else c - step, k)
        if c == failing or (c > failing if up else c < failing):
            continue
        if fails(c):
            return c
        passing = c  # it held: a closer bound for the next decimal
    return failing


def _slot(path: tuple, value, where: Where, numeric: bool = False, integer: bool = False,
          open_low: bool = False) -> Slot:
    """The slot of a declared value, read as `sampling.draw_value` reads it."""
    if isinstance(value, dict) and "one_of" in value:
        return Slot(path, value, where, options=list(value["one_of"]))
    if isinstance(value, dict):
        lo, hi = value.get("uniform") or value["within"]
        return Slot(path, value, where, lo=lo, hi=hi, integer=integer, open_low=open_low)
    if isinstance(value, list) and not numeric:
        return Slot(path, value, where, options=list(value))
    if isinstance(value, list):
        return Slot(path, value, where, lo=value[0], hi=value[1], integer=integer, open_low=open_low)
    return Slot(path, value, where, options=[value])


def _low(value):
    """The low end of a range, `[lo, hi]`, `{uniform: ...}` or a normal's `within:`; None for a choice."""
    if isinstance(value, list):
        return value[0]
    if isinstance(value, dict) and ("uniform" in value or "within" in value):
        return (value.get("uniform") or value["within"])[0]
    return None


def _at(mapping, key) -> Where:
    if isinstance(mapping, LocDict) and key in mapping:
        return mapping.value_at(key)
    return getattr(mapping, "where", None) or Where("<given>", 1, 1)


class Space:
    """A properties file's `given:` as slots, read in the order `sampling.Sampler.draw` draws them."""

    def __init__(self, pf: PropertyFile):
        self.pf = pf
        given = pf.space.given or LocDict()
        self.given = given
        self.folder = pf.path.parent
        goals = [f"g{k + 1}" for k in range(pf.space.n_goals)]
        partner = given.get("partner") or LocDict()
        self.partner = partner
        self.population = partner.get("population", "population")
        slots = []
        if "robot_goal" in pf.space.parameters:
            slots.append(_slot(("robot_goal",), given.get("robot_goal", goals), _at(given, "robot_goal")))
        for key, default in (("kind", "human"), ("commitment", ["hard", "soft", "none"]), ("goal", goals),
                             ("subject", "typical")):
            slots.append(_slot(("partner", key), partner.get(key, default), _at(partner, key)))
        params = partner.get("parameters") or LocDict()
        for name, value in params.items():
            d = DECLARED[name]  # its declared low end is open: a range starting there leaves it out
            slots.append(_slot(("partner", "parameters", name), value, _at(params, name), True,
                               open_low=d.low_open and _low(value) == d.low))
        self.population_subject = "population" in (next(s for s in slots if s.path == ("partner", "subject")).options
                                                   or [])
        if self.population_subject:
            slots.append(Slot(SUBJECT_VALUES, "population", _at(partner, "subject")))
        tray = given.get("tray") or LocDict()
        for key, value in tray.items():
            slots.append(_slot(("tray", key), value, _at(tray, key), True))
        overrides = given.get("overrides") or LocDict()
        for key, value in overrides.items():
            current = pf.space.parameters.get(str(key).rsplit(".", 1)[-1])
            integer = isinstance(current, int) and not isinstance(current, bool)
            numeric = not isinstance(value, list) or len(value) == 2 and all(is_number(v) for v in value)
            slots.append(_slot(("overrides", key), value, _at(overrides, key), numeric, integer))
        slots.append(_slot(("seed",), given.get("seed", list(DEFAULT_SEEDS)), _at(given, "seed"), True, True))
        slots.append(_slot(("duration",), given.get("duration", DEFAULT_DURATION), _at(given, "duration"), True))
        self.slots = slots

    def slot(self, path: tuple) -> Slot:
        return next(s for s in self.slots if s.path == path)

    # ---- a trial config -> values of the slots
    def values_of(self, raw: LocDict) -> dict:
        """The slots' values that give `raw`'s trial; one located `SourceError` for what lies outside."""
        for key in raw:
            if key not in SCENARIO_KEYS:
                raise SourceError(f"{key}: not part of a scenario of given: (a scenario sets "
                                  "robot_goal, partner, plant.tray, overrides, goals, seed, limits.duration)",
                                  raw.at(key))
        values: dict = {}

        def take(path: tuple, x, where: Where) -> None:
            s = self.slot(path)
            if not s.holds(x):
                raise s.outside(x, where)
            values[path] = x

        if "robot_goal" in self.pf.space.parameters:
            if raw.get("robot_goal") is None:
                raise SourceError("robot_goal: missing; the given: space draws the robot's goal", _at(raw, "robot_goal"))
            take(("robot_goal",), raw["robot_goal"], raw.value_at("robot_goal"))
        elif raw.get("robot_goal") is not None:
            raise SourceError("robot_goal: the chart has no robot_goal parameter", raw.value_at("robot_goal"))
        goals = dict(raw.get("goals") or {})
        if goals != dict(self.pf.space.goals or {}):
            raise SourceError("goals: not the given: space's goal layout" + (
                f" (given.goals at {_at(self.given, 'goals')})" if self.pf.space.goals else " (given: states none)"),
                _at(raw, "goals"))
        self._partner(raw.get("partner") or LocDict(), _at(raw, "partner"), values, take)
        plant = raw.get("plant") or LocDict()
        if plant.get("kind", "sim") != "sim" or set(plant) - {"kind", "tray"}:
            raise SourceError("plant: a scenario of given: is on the simulated tray ({kind: sim, tray: ...})",
                              _at(raw, "plant"))
        tray = plant.get("tray") or LocDict()
        self._same_keys("plant.tray", tray, self.given.get("tray") or {}, _at(plant, "tray"))
        for key, x in tray.items():
            take(("tray", key), x, _at(tray, key))
        overrides = raw.get("overrides") or LocDict()
        self._same_keys("overrides", overrides, self.given.get("overrides") or {}, _at(raw, "overrides"))
        for key, x in overrides.items():
            take(("overrides", key), x, _at(overrides, key))
        take(("seed",), raw.get("seed", 0), _at(raw, "seed"))
        limits = raw.get("limits") or LocDict()
        if set(limits) - {"duration"}:
            raise SourceError("limits: a scenario of given: sets only limits.duration", _at(raw, "limits"))
        take(("duration",), limits.get("duration", DEFAULT_DURATION), _at(limits, "duration"))
        for s in self.slots:  # a field the trial does not use (a goal of nobody): its simplest value
            values.setdefault(s.path, self._simplest(s))
        return values

    def _partner(self, partner, where: Where, values: dict, take) -> None:
        for key in partner:
            if key not in PARTNER_KEYS:
                raise SourceError(f"partner.{key}: not part of a scenario of given:", partner.at(key))
        take(("partner", "kind"), partner.get("kind", "none"), _at(partner, "kind") if partner else where)
        if partner.get("kind", "none") == "none":
            return
        take(("partner", "commitment"), partner.get("commitment"), _at(partner, "commitment"))
        if partner["commitment"] != "none":
            goal, options = partner.get("goal"), self.slot(("partner", "goal")).options or []
            if "same" in options and goal == values.get(("robot_goal",)) and \
                    (goal not in options or options.index("same") < options.index(goal)):
                goal = "same"
            take(("partner", "goal"), goal, _at(partner, "goal"))
        if partner.get("population", "population") != self.population:
            raise SourceError(f"partner.population: {shown(partner.get('population', 'population'))} is not the "
                              f"given: space's {self.population!r}", _at(partner, "population"))
        params = dict(partner.get("parameters") or {})
        stated = dict(self.partner.get("parameters") or {})
        subject = partner.get("subject", "typical")
        if self.population_subject and subject == "typical" and set(params) == set(DECLARED) != set(stated):
            values[SUBJECT_VALUES] = {k: v for k, v in params.items() if k not in stated}
            subject = "population"  # a new subject's values, as the space draws one
        else:
            self._same_keys("partner.parameters", params, stated, _at(partner, "parameters"))
        take(("partner", "subject"), subject, _at(partner, "subject"))
        for name in stated:
            take(("partner", "parameters", name), params[name], _at(partner.get("parameters"), name))

    @staticmethod
    def _same_keys(what: str, mapping, stated, where: Where) -> None:
        extra, missing = [k for k in mapping if k not in stated], [k for k in stated if k not in mapping]
        if extra or missing:
            said = "; ".join(x for x in (f"sets {', '.join(map(str, extra))}" if extra else "",
                                         f"leaves out {', '.join(map(str, missing))}" if missing else "") if x)
            raise SourceError(f"{what}: {said}, not the keys the given: space draws "
                              f"({', '.join(map(str, stated)) or 'none'})", where)

    def _simplest(self, s: Slot):
        if s.path == SUBJECT_VALUES:
            return self._first_subject() or {}
        if s.options is None and s.open_low and s.simplest() == s.lo:  # an open low end: the middle
            return (s.lo + s.hi) / 2
        return s.simplest()

    def _first_subject(self) -> dict | None:
        """The values of the population's first new subject its model accepts (numbers from 0, as
        hypothesis would shrink to), without those `given:` states itself."""
        stated = self.partner.get("parameters") or {}
        for number in range(TRIES):
            drawn = new_subject(self.population, self.folder, number)
            if drawn is not None:
                return {k: v for k, v in drawn.items() if k not in stated}
        return None

    # ---- values of the slots -> a scenario
    def scenario(self, values: dict) -> Scenario:
        """As `Sampler.draw` builds a scenario from its draws."""
        robot_goal = values.get(("robot_goal",))
        partner: dict = {"kind": "none"}
        if values[("partner", "kind")] != "none":
            commitment = values[("partner", "commitment")]
            partner = {"kind": "human", "commitment": commitment}
            if commitment != "none":
                goal = values[("partner", "goal")]
                partner["goal"] = robot_goal if goal == "same" else goal
            partner["population"] = self.population
            subject = values[("partner", "subject")]
            params = {p[2]: v for p, v in values.items() if p[:2] == ("partner", "parameters")}
            if subject == "population":
                subject, params = "typical", {**values[SUBJECT_VALUES], **params}
            partner["subject"] = subject
            if params:
                partner["parameters"] = params
        tray = {p[1]: v for p, v in values.items() if p[0] == "tray"}
        overrides = {p[1]: v for p, v in values.items() if p[0] == "overrides"}
        return Scenario(robot_goal, partner, tray, overrides, values[("seed",)], float(values[("duration",)]),
                        self.pf.space.goals)

    def shrink_slot(self, s: Slot, current, fails):
        if s.path == SUBJECT_VALUES:  # the first new subject, the number hypothesis would shrink to
            first = self._first_subject()
            return first if first is not None and first != current and fails(first) else current
        return s.shrink(current, fails)


# ---------------------------------------------------------------- the command's work


def read_failure(pf: PropertyFile, path: Path) -> tuple[Space, dict, dict]:
    """The trial config at `path` as values of `pf`'s space, and its own run's verdict per property
    (name -> Violation | None | 'n/a'). Bad input raises `SourceError`."""
    raw = load_yaml(path)
    if not isinstance(raw, LocDict):
        raise SourceError("a trial config must be a mapping of keys to values", Where(str(path), 1, 1))
    fields.require(TRIAL, raw)
    config = trial_config_from(raw, path)
    if config.behaviour_path.resolve() != pf.chart.resolve():
        raise SourceError(f"behaviour: {raw['behaviour']} is {config.behaviour_path.resolve()}, not the chart "
                          f"verified ({pf.chart.resolve()})", raw.value_at("behaviour"))
    space = Space(pf)
    values = space.values_of(raw)
    partner = dict(raw.get("partner") or {})
    trace = Trace(run_text(path.read_text(encoding="utf-8"), path), pf.shape, human_values(partner, path.parent))
    return space, values, check_trace(pf, trace)


def shrink_failure(pf: PropertyFile, path: Path, out: Path, plot: bool = True, progress=None) -> list[PropertyResult]:
    """Every property the trial config at `path` violates, shrunk from it to its smallest failing
    scenario of `pf`'s `given:` and written to `out` as verify writes its counterexamples; the
    properties it does not violate as 'held' (or 'n/a', outside their `where:`)."""
    space, start, verdicts = read_failure(pf, path)
    out = Path(out).resolve()
    cache: dict = {}

    def verdicts_of(values: dict):
        scenario = space.scenario(values)
        key = scenario.key()
        if key not in cache:
            try:
                cache[key] = check_trace(pf, trace_of(pf, scenario, out / "scenario.yaml"))
            except SourceError as exc:
                if not refused(exc):
                    raise
                cache[key] = "rejected"  # a subject the plant refuses is no scenario: it does not fail
        return scenario, cache[key]

    results = []
    for prop in pf.properties:
        started = time.perf_counter()
        verdict = verdicts[prop.name]
        if not isinstance(verdict, Violation):
            results.append(PropertyResult(prop.name, "held" if verdict is None else "n/a", 0, 1, 0.0, prop.doc))
            continue
        target = out / f"{trial_name(pf, prop.name)}.yaml"
        if target == path.resolve():
            raise SourceError(f"its shrunk counterexample of {prop.name} would be written over it (name another --out)",
                              file=path)
        counts = {"trials": 0}

        def fails(values: dict) -> bool:
            counts["trials"] += 1
            found = verdicts_of(values)[1]
            return found != "rejected" and isinstance(found[prop.name], Violation)

        values = dict(start)
        if not fails(values):
            raise ShrinkError(f"{path}: the file's trial violates {prop.name}, its scenario's does not")
        for _ in range(PASSES):
            changed = False
            for s in space.slots:
                now = space.shrink_slot(s, values[s.path], lambda v, s=s: fails({**values, s.path: v}))
                if now != values[s.path]:
                    values[s.path], changed = now, True
            if not changed:
                break
        scenario, found = verdicts_of(values)
        result = PropertyResult(prop.name, "failed", 0, counts["trials"], 0.0, prop.doc)
        write_counterexample(pf, prop.name, scenario, found[prop.name], out, plot, result)
        result.seconds = round(time.perf_counter() - started, 2)
        results.append(result)
        if progress:
            progress(prop.name, None, result)
    return results
