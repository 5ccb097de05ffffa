"""Properties files: read, checked against their declaration, compiled with the chart compiler, and
evaluated over a trial's `Trace`.

The temporal forms, over the recorded periods of one trial:

| form | holds when |
|---|---|
| `always: E` | E on every period |
| `never: E` | E on no period |
| `eventually: E` + `within: T` | E on some period at most T s after the grasp (no `within`: before the end) |
| `whenever: A` + `then: B` + `within: T` | every period with A is followed, within T s (0: the same period), by one with B |
| `at_end: E` | E on the last period |

`where: E` (scenario values only) limits a property to the trials it is about; the others do not
count as its examples.
"""

from __future__ import annotations

import ast
import math
from dataclasses import dataclass, field
from pathlib import Path

from proactive_hri.config import fields
from proactive_hri.statecharts.expressions import Scope, Symbol, compile_expr, parse_expr
from proactive_hri.config.fields import SourceErrors
from proactive_hri.statecharts.language import did_you_mean
from proactive_hri.config.source import LocDict, SourceError, Where, load_yaml

from .. import charts
from .scenario import ScenarioSpace, chart_spec
from ..schemas import PROPERTIES
from ..partner_files import subject_problems
from ..property_schema import FORMS, goal_problems
from .signals import (OTHER_OUTCOMES, PARTNER_EVENTS, PARTNER_KINDS, ROW_SIGNALS, SCENARIO_FUNCTIONS, SCENARIO_NAMES,
                      TRIAL_SIGNALS, ChartShape, Trace, chart_shape, env_of, vocabulary_for)

DEFAULT_EXAMPLES = 100
GOAL_SIGNALS = {d.name for d in (*ROW_SIGNALS, *TRIAL_SIGNALS) if d.type == "goal"}  # shown as g1, ..., none
EPS = 1e-9  # s: times on the loop's clock are multiples of its period, up to rounding


@dataclass
class Violation:
    property: str
    t: float  # s, on the loop's clock
    row: int
    message: str
    grasp_t: float = 0.0  # s, the grasp on the loop's clock: what a trial's JSON and plot count from

    def line(self) -> str:
        return f"t = {self.t - self.grasp_t:.3f} s after the grasp: {self.message}"


@dataclass
class Property:
    name: str
    form: str
    text: str  # the form's expression
    where: Where
    doc: str = ""
    then: str | None = None
    within: float | None = None
    main: object = None  # Compiled
    consequence: object = None
    filter: object = None
    names: tuple = ()  # signals the expressions read, shown in a violation
    where_text: str | None = None  # the `where:` as written (the estimate evaluates it on arrays)

    def applies(self, trace: Trace) -> bool:
        if self.filter is None:
            return True
        cursor, env = env_of(trace)
        return bool(self.filter.make(env)())

    def check(self, trace: Trace) -> Violation | None:
        """The first violation of this property in the trace, or None."""
        cursor, env = env_of(trace)
        f = self.main.make(env)
        t = trace.columns["t"]
        rows = trace.rows

        def at(i: int, what: str) -> Violation:
            cursor.i = i
            shown = ", ".join(f"{n} = {_show(cursor[n], n in GOAL_SIGNALS)}" for n in self.names)
            state = trace.state_names[trace.state_ids[i]]
            return Violation(self.name, t[i], i, f"{what} (in {state}{'; ' + shown if shown else ''})",
                             trace.values["grasp_t"])

        if self.form == "at_end":
            cursor.i = rows - 1
            return None if f() else at(rows - 1, f"at_end `{self.text}` is false at the end")
        if self.form in ("always", "never"):
            want = self.form == "always"
            for i in range(rows):
                cursor.i = i
                if bool(f()) != want:
                    return at(i, f"{self.form} `{self.text}` is {'false' if want else 'true'}")
            return None
        if self.form == "eventually":
            limit = trace.values["grasp_t"] + (self.within if self.within is not None else math.inf)
            for i in range(rows):
                if t[i] > limit + EPS:
                    return at(i - 1, f"eventually `{self.text}` did not happen within {self.within:g} s of the grasp")
                cursor.i = i
                if f():
                    return None
            return at(rows - 1, f"eventually `{self.text}` did not happen before the trial ended")
        g = self.consequence.make(env)  # whenever A then B within T
        after = [0] * rows
        nxt = None
        for i in range(rows - 1, -1, -1):
            cursor.i = i
            if g():
                nxt = i
            after[i] = nxt
        within = self.within if self.within is not None else math.inf
        for i in range(rows):
            cursor.i = i
            if f():
                j = after[i]
                if j is None or t[j] - t[i] > within + EPS:
                    late = "never" if j is None else f"only {t[j] - t[i]:.3f} s later"
                    return at(i, f"whenever `{self.text}`, then `{self.then}` within {within:g} s: {late}")
        return None


def _show(value, goal: bool = False) -> str:
    if goal and isinstance(value, (int, float)) and not isinstance(value, bool):  # a goal index, -1 for none
        return "none" if value < 0 else f"g{int(value) + 1}"
    if isinstance(value, float):
        return f"{value:.4g}"
    if value is None:
        return "none"
    return str(value)


@dataclass
class PropertyFile:
    path: Path
    name: str
    chart: Path
    spec: object
    shape: ChartShape
    space: ScenarioSpace
    properties: list[Property] = field(default_factory=list)
    examples: int = DEFAULT_EXAMPLES
    doc: str = ""
    listed_at: Where | None = None  # where `properties:` is written

    def property(self, name: str) -> Property:
        return next(p for p in self.properties if p.name == name)


def default_properties(chart: Path) -> Path:
    """`behaviours/hard.yaml` -> `behaviours/hard.props.yaml`."""
    return chart.with_name(chart.name.rsplit(".", 1)[0] + ".props.yaml")


def _chart_of(tree: LocDict, path: Path, chart) -> Path:
    if chart is not None:  # a name or a path, as a command line gives it
        return charts.resolve(str(chart), Path.cwd())
    if "behaviour" in tree:
        try:
            return charts.resolve(tree["behaviour"], path.parent)
        except LookupError as exc:
            raise SourceError(str(exc.args[0]), tree.at("behaviour")) from None
    if path.name.endswith(".props.yaml"):
        return path.with_name(path.name[: -len(".props.yaml")] + ".yaml")
    raise SourceError("which chart are these properties of? name it with `behaviour:`", tree.where)


def _text_names(shape: ChartShape) -> dict:
    leaves = sorted({s.rsplit(".", 1)[-1] for s in shape.finals})
    states = sorted(shape.states)
    return {"in_state": ("state", states), "was_in": ("state", states), "entered": ("state", states),
            "happened": ("partner event", PARTNER_EVENTS), "partner_is": ("partner kind", PARTNER_KINDS),
            "outcome_is": ("outcome", (*leaves, *OTHER_OUTCOMES))}


def _check_texts(expr, names: dict) -> None:
    """A quoted argument names something that exists: a state of the chart, a partner event, ..."""
    for node in ast.walk(expr.tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in names:
            what, known = names[node.func.id]
            for arg in node.args:
                if isinstance(arg, ast.Constant) and isinstance(arg.value, str) and arg.value not in known:
                    hint = did_you_mean(arg.value, list(known)) or f"known: {', '.join(known)}"
                    raise SourceError(f"unknown {what} {arg.value!r} in `{expr.text}`", expr.where, hint=hint)


def _signal_names(expr, symbols: dict) -> list[str]:
    return [n.id for n in ast.walk(expr.tree) if isinstance(n, ast.Name) and n.id in symbols]


# The property files this process has loaded, by (file, chart), for the trials that check them: a command
# loads its file afresh (`load_fresh`: it may have been edited since) and the workers it forks find it
# here; a worker that was not forked loads it once (`loaded`).
_LOADED: dict = {}


def load_fresh(path: str | Path, chart: str | Path) -> PropertyFile:
    """`load_properties`, with every property file this process had loaded forgotten first."""
    _LOADED.clear()
    pf = _LOADED[(str(path), str(chart))] = load_properties(path, chart)
    return pf


def loaded(path: str | Path, chart: str | Path) -> PropertyFile:
    """The property file `load_fresh` loaded (loaded here if this process has not)."""
    key = (str(path), str(chart))
    if key not in _LOADED:
        _LOADED[key] = load_properties(path, chart)
    return _LOADED[key]


def load_properties(path: str | Path, chart: str | Path | None = None) -> PropertyFile:
    """Read, check and compile a properties file; every problem is one `file:line:col` line (`SourceErrors`)."""
    path = Path(path)
    tree = load_yaml(path)
    if not isinstance(tree, LocDict):
        raise SourceError("a properties file is a mapping with `properties:`", Where(str(path), 1, 1))
    fields.require(PROPERTIES, tree, Where(str(path), 1, 1))
    chart_file = _chart_of(tree, path, chart)
    spec = chart_spec(str(Path(chart_file).resolve()))
    shape = chart_shape(spec)
    space = ScenarioSpace(tree.get("given"), spec.parameters, tree.where)
    problems: list[SourceError] = list(space.problems) + subject_problems(tree.get("given"), path.parent)
    problems += goal_problems(spec, space.n_goals)

    vocab = vocabulary_for(spec.parameters)
    symbols = {name: Symbol("input", d.type, key=name, origin="signal") for name, d in vocab.inputs.items()}
    scope = Scope(symbols, dict(vocab.functions), {}, label=f"the signals of {spec.name}'s trials")
    scenario_names = SCENARIO_NAMES | {n for n in symbols if n.startswith("human_")} | \
        {n for n in symbols if vocab.inputs[n].doc == "chart parameter"}
    scenario_scope = Scope({n: s for n, s in symbols.items() if n in scenario_names},
                           {n: f for n, f in vocab.functions.items() if n in SCENARIO_FUNCTIONS}, {},
                           label="the scenario (a `where:` reads no trial signal)")
    names = _text_names(shape)

    def compiled(entry: LocDict, key: str, in_scope: Scope, role: str):
        expr = parse_expr(entry[key], entry.value_at(key), texts=True)
        _check_texts(expr, names)
        return expr, compile_expr(expr, in_scope, "bool", role)

    out = []
    listed = tree["properties"] or LocDict()  # `properties:` alone: a file of none yet
    for name, entry in listed.items():
        where = listed.at(name)
        forms = [f for f in FORMS if f in entry]
        try:
            if len(forms) != 1:
                raise SourceError(f"property {name}: needs exactly one of {', '.join(FORMS)}, has "
                                  f"{', '.join(forms) or 'none'}", where)
            form = forms[0]
            if ("then" in entry) != (form == "whenever"):
                raise SourceError(f"property {name}: `then:` goes with `whenever:`, and only with it",
                                  entry.at("then") if "then" in entry else where)
            if "within" in entry and form not in ("eventually", "whenever"):
                raise SourceError(f"property {name}: `within:` goes with `eventually:` or `whenever:`", entry.at("within"))
            main_expr, main = compiled(entry, form, scope, f"property {name}")
            prop = Property(name, form, main_expr.text, entry.value_at(form), str(entry.get("doc", "")),
                            within=entry.get("within"), main=main)
            shown = _signal_names(main_expr, symbols)
            if form == "whenever":
                then_expr, prop.consequence = compiled(entry, "then", scope, f"property {name}")
                prop.then = then_expr.text
                shown += _signal_names(then_expr, symbols)
            if "where" in entry:
                where_expr, prop.filter = compiled(entry, "where", scenario_scope, f"the where of {name}")
                prop.where_text = where_expr.text
            prop.names = tuple(dict.fromkeys(shown))
            out.append(prop)
        except SourceError as exc:
            problems.extend(getattr(exc, "problems", [exc]))
    if problems:
        raise SourceErrors(sorted(problems, key=lambda p: (p.where.line, p.where.col) if p.where else (0, 0)))
    return PropertyFile(path, str(tree.get("name", spec.name)), Path(chart_file), spec, shape, space, out,
                        int(tree.get("examples", DEFAULT_EXAMPLES)), str(tree.get("doc", "")), tree.at("properties"))


def check_trace(props: PropertyFile, trace: Trace) -> dict:
    """Every property of a file on one trace: name -> Violation, None (holds) or 'n/a' (its where is false)."""
    return {p.name: (p.check(trace) if p.applies(trace) else "n/a") for p in props.properties}
