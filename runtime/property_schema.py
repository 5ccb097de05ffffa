"""The declaration of a properties file (`behaviours/hard.props.yaml`): its scenario space and its properties.

A value of the scenario space (`given:`) is fixed (`3.0`, `g1`), a range of numbers (`[lo, hi]`),
or a choice (`{one_of: [a, b]}`; for goals, commitments and subjects a plain list is a choice).
For `proactive verify --estimate`, which draws scenarios as a distribution, a value may also be a
weighted choice (`{one_of: [a, b], weights: [3, 1]}`), `{uniform: [lo, hi]}` or a truncated normal
(`{normal: [mean, sd], within: [lo, hi]}`), and `partner.subject: population` draws a new subject
per trial as the population file draws its own. A range is uniform, a choice without weights even.
The bounds of every subject parameter are those `plant/humans/params.py` declares, those of the
tray those of a trial config, so a range outside them is a `file:line:col` error here.
Expressions are checked later, against the signals (`runtime/verify/signals.py`).

`runtime/schemas.py` calls `declare` with the trial config's own parts (goals, tray bounds,
subject, ...), so a properties file and a trial config read the same, and nothing here imports it.
"""

from __future__ import annotations

from dataclasses import dataclass

from proactive_hri import statecharts
from proactive_hri.config.fields import AnyOf, Bool, Field, Free, Goal, Int, ListOf, Map, Num, Str, _problem
from proactive_hri.config.source import SourceError, Where, is_number, shown
from proactive_hri.plant.humans.params import COMMITMENTS, DECLARED


FORMS = ("always", "never", "eventually", "whenever", "at_end")
MIN_SCENARIO_SECONDS = 1.0  # a trial that ends before the partner can grasp the tray shows a property nothing


DISTRIBUTIONS = ("one_of", "uniform", "normal")  # the mappings a value of `given:` may be
MAX_CHOICES = 1000


@dataclass(frozen=True)
class Distribution(Field):
    """A value's distribution as a mapping: `{one_of: [...], weights: [...]}`, and for numbers
    `{uniform: [lo, hi]}` or `{normal: [mean, sd], within: [lo, hi]}` (the normal truncated to the
    range, which must lie within `item`'s bounds). Each problem is one line at its own place."""

    item: Field = None
    numeric: bool = False

    def expected(self) -> str:
        return "{one_of: [...], weights: [...]}" + (", {uniform: [lo, hi]} or {normal: [mean, sd], within: [lo, hi]}"
                                                    if self.numeric else "")

    def _forms(self) -> dict:
        choices = ListOf(item=self.item, min_items=1, max_items=MAX_CHOICES)
        weights = ListOf(item=Num("a choice's weight", minimum=0.0), min_items=1, max_items=MAX_CHOICES)
        forms = {"one_of": Map(fields={"one_of": choices, "weights": weights}, required=("one_of",))}
        if self.numeric:
            pair = ListOf(item=self.item, min_items=2, max_items=2)
            forms["uniform"] = Map(fields={"uniform": pair}, required=("uniform",))
            forms["normal"] = Map(fields={"normal": ListOf(item=Num(), min_items=2, max_items=2), "within": pair},
                                  required=("normal", "within"))
        return forms

    def _check(self, value, at, path, problems):
        forms = self._forms()
        if not isinstance(value, dict):
            problems.append(_problem(path, f"needs {self.expected()}, got {shown(value)}", at))
            return
        named = [k for k in value if k in forms]
        if len(named) != 1:
            unknown = next((k for k in value if k not in ("weights", "within")), None)
            what = (f"unknown distribution {shown(unknown)}" if not named and unknown is not None else
                    f"one distribution at a time, got {', '.join(named)}" if named else "which distribution?")
            problems.append(_problem(path, f"{what} (known: {', '.join(forms)})", at))
            return
        form = named[0]
        found: list = []
        forms[form].check(value, at, path, found)
        if found:
            problems.extend(found)
            return
        key_at = getattr(value, "value_at", lambda key: at)
        if form == "one_of" and "weights" in value:
            weights = value["weights"]
            if len(weights) != len(value["one_of"]):
                problems.append(_problem(f"{path}.weights", f"needs one weight per choice ({len(value['one_of'])}), "
                                         f"got {len(weights)}", key_at("weights")))
            elif not sum(weights) > 0:
                problems.append(_problem(f"{path}.weights", "needs a weight above 0", key_at("weights")))
        for key in ("uniform", "within"):
            pair = value.get(key)
            if pair is not None and all(is_number(v) for v in pair) and pair[0] > pair[1]:
                problems.append(_problem(f"{path}.{key}", f"the range [{pair[0]}, {pair[1]}] is empty (low above high)",
                                         key_at(key)))
        if form == "normal" and not value["normal"][1] >= 0:
            problems.append(_problem(f"{path}.normal", f"the sd must be >= 0, got {value['normal'][1]}",
                                     key_at("normal")))

    def _schema(self):
        return {"anyOf": [f.schema() for f in self._forms().values()]}


@dataclass(frozen=True)
class Value(Field):
    """One value of `given:`: the item itself, a list (a choice; for numbers a range `[lo, hi]`), or a
    `Distribution` mapping, told apart by their YAML type so that a problem is reported once."""

    item: Field = None
    numeric: bool = False

    def expected(self) -> str:
        return f"{self.item.expected()}, a list or a distribution"

    def _options(self):
        listed = ListOf(item=self.item, min_items=2, max_items=2) if self.numeric else \
            ListOf(item=self.item, min_items=1, max_items=MAX_CHOICES)
        return self.item, listed, Distribution(item=self.item, numeric=self.numeric)

    def _check(self, value, at, path, problems):
        item, listed, distribution = self._options()
        chosen = distribution if isinstance(value, dict) else listed if isinstance(value, list) else item
        chosen.check(value, at, path, problems)

    def _schema(self):
        return {"anyOf": [o.schema() for o in self._options()]}


def choice_of(item: Field, doc: str = "", *extra: Field) -> Field:
    """One value, a list of values to choose from, or `{one_of: [...], weights: [...]}`; `extra`:
    further single values (`population` for a subject)."""
    single = AnyOf(options=(item, *extra)) if extra else item
    return Value(doc, item=single)


def range_of(number: Num, doc: str = "") -> Field:
    """A number, a range `[lo, hi]`, or a distribution of numbers, each within `number`'s bounds."""
    return Value(doc or number.doc, item=number, numeric=True)


def range_problems(value, where: Where, path: str) -> list[SourceError]:
    """A value of `given.overrides` (free there: a chart's parameters are checked against the chart):
    a number's distribution checked as every other value's."""
    problems: list = []
    if isinstance(value, dict):
        Distribution(item=Num(), numeric=True).check(value, where, path, problems)
    return problems


def _human(name: str) -> AnyOf:
    d = DECLARED[name]
    return range_of(Num(d.doc, unit=d.unit, maximum=d.high, **({"above": d.low} if d.low_open else {"minimum": d.low})))


def declare(*, goals: Field, tray_bounds: dict, subject: Field, path: Field, text: Field, dotted: str, name: str,
            max_seed: int, max_trial_seconds: float) -> Map:
    """The PROPERTIES declaration, from the trial config's parts."""
    EXPR = AnyOf("an expression over the signals (`proactive verify --signals` lists them)",
                 (Str(max_length=500), Bool(), Num()))

    PARTNER = Map("who holds the other end: a simulated human (plant/humans), or nobody", {
        "kind": choice_of(Str(enum=("human", "none")), "human or none (a list: either)"),
        "commitment": choice_of(Str(enum=COMMITMENTS), "how firmly the human holds to its goal"),
        "goal": choice_of(AnyOf(options=(Goal(), Str(enum=("same",)))),
                          "the human's goal (ignored for a goal-less human); `same`: the robot's"),
        "population": path,
        "subject": choice_of(subject, "a subject of the population, or `typical`; `population`: a new subject "
                             "each trial, drawn as the population draws its own", Str(enum=("population",))),
        "parameters": Map("subject parameters replaced by drawn values, within their declared ranges",
                          {name: _human(name) for name in DECLARED}, nullable=True),
    }, nullable=True)

    GIVEN = Map("the scenario space: every trial hypothesis may draw", {
        "robot_goal": choice_of(Goal(), "the robot's goal"),
        "goals": goals,
        "partner": PARTNER,
        "tray": Map("tray parameters", {name: range_of(Num(unit=unit, minimum=lo, above=above, maximum=hi))
                                        for name, (unit, lo, above, hi) in tray_bounds.items()}, nullable=True),
        "overrides": Map("chart parameters by name: a value, a range [lo, hi] or {one_of: [...]}",
                         extra=Free(), key_pattern=dotted, nullable=True),
        "seed": range_of(Int("the trial's seed", minimum=0, maximum=max_seed)),
        # at least a second: a shorter trial records no period for a property to read (1e-300 s ran none)
        "duration": range_of(Num("the trial's time limit", unit="s", minimum=MIN_SCENARIO_SECONDS,
                                 maximum=max_trial_seconds)),
    }, nullable=True)

    PROPERTY = Map("one property of every trial of the scenario space", {
        "doc": text,
        "where": EXPR,
        "always": EXPR,
        "never": EXPR,
        "eventually": EXPR,
        "whenever": EXPR,
        "then": EXPR,
        "at_end": EXPR,
        "within": Num("how long after the grasp (eventually) or the trigger (whenever)", unit="s", minimum=0.0,
                      maximum=max_trial_seconds),
    })

    PROPERTIES = Map("what a behaviour must do, for hypothesis to try to break over the plant", {
        "name": Str("the file's name in reports (default: the chart's)", pattern=name, max_length=100),
        "doc": text,
        "behaviour": Str("the chart these properties are of (default: X.yaml beside X.props.yaml)", max_length=4096),
        "examples": Int("trials per property (the command's --examples overrides it)", minimum=1, maximum=100_000),
        "given": GIVEN,
        "properties": Map("property name -> property", extra=PROPERTY, key_pattern=name, max_keys=200, nullable=True),
    }, required=("properties",))
    return PROPERTIES


def goal_problems(spec, n_goals: int) -> list[SourceError]:
    """A goal literal of the chart beyond the scenarios' layout (g999 with three goals), at the chart's line:
    every trial would refuse it."""
    from .control.vocabulary import ROBOT_VOCABULARY  # imported here: the vocabulary is the runtime's, below this

    try:
        chart = statecharts.compile(spec, ROBOT_VOCABULARY)
    except SourceError:
        return []  # the chart's own problems are its check's, reported when its trials are built
    if chart.max_goal is None or chart.max_goal < n_goals:
        return []
    return [SourceError(f"goal g{chart.max_goal + 1} is not a goal of the scenarios' layout (it has g1 to g{n_goals})",
                        chart.goal_literals[chart.max_goal], key="given.goals")]
