"""Loading: keys, uses, include, overrides, required parameters, YAML 1.1 words."""

import pytest

from proactive_hri import statecharts
from proactive_hri.statecharts import SpecError

LIB = "statechart: lib\nparameters:\n  F_max: 12.0   # N, largest force\n  M: {x: 8.0, y: 8.0}\n  on: 1\n"
CHART = """
statechart: c
uses: lib
parameters:
  goal: null    # required
  hold: 0.5     # s
initial: off
states:
  off:
    transitions: [{to: inner, after: hold}]
  inner:
    include: sub
    with: {target: goal}
"""
SUB = """
statechart: sub
uses: lib
parameters:
  target: null
  odds: {weak: 0.8, strong: 0.2}
initial: go
states:
  go:
    enter: point(target)
    transitions: [{to: end, when: near(target)}]
  end: {final: true}
"""


@pytest.fixture
def files(write):
    write("lib", LIB)
    write("sub", SUB)
    return write("c", CHART)


def test_uses_inherits_parameters_and_comments(files):
    spec = statecharts.load(files, {"goal": 1})
    assert spec.parameters == {"F_max": 12.0, "M": {"x": 8.0, "y": 8.0}, "on": 1, "goal": 1, "hold": 0.5}
    assert spec.params["F_max"].origin == "lib" and spec.params["F_max"].comment == "N, largest force"
    assert spec.params["hold"].comment == "s"


def test_yaml_11_words_stay_names(files):
    spec = statecharts.load(files, {"goal": 1})
    assert spec.initial == "off" and "off" in spec.states and "on" in spec.parameters


def test_required_parameter_unbound(files):
    with pytest.raises(SpecError) as err:
        statecharts.load(files)
    assert err.value.message == "parameter 'goal' of 'c' is required (declared null) and unbound"
    assert "overrides={'goal': ...}" in err.value.hint and err.value.where.line == 4


def test_required_parameter_unbound_allowed_for_the_linter(files):
    assert statecharts.load(files, require_bound=False).parameters["goal"] is None


def test_override_forms(files):
    spec = statecharts.load(files, {"goal": 2, "c.hold": 0.7, "lib.F_max": 15, "M.x": 9.0, "sub.odds": {"weak": 1.0}})
    p = spec.parameters
    assert (p["goal"], p["hold"], p["F_max"], p["M"]) == (2, 0.7, 15, {"x": 9.0, "y": 8.0})
    sub = spec.states["inner"].include.spec
    assert sub.parameters["F_max"] == 15  # a library parameter is one value in the whole tree
    assert sub.parameters["odds"] == {"weak": 1.0}


def test_inherited_parameter_by_plain_name_applies_to_included_charts(files):
    spec = statecharts.load(files, {"goal": 0, "F_max": 20.0})
    assert spec.states["inner"].include.spec.parameters["F_max"] == 20.0


@pytest.mark.parametrize("key, value, message, hint", [
    ("hld", 1, "override 'hld': no such parameter in 'c'", "did you mean 'hold'?"),
    ("M.z", 1.0, "override 'M.z': table 'M' has no entry 'z'", "its entries: x, y"),
    ("hold.x", 1.0, "override 'hold.x': 'hold' is not a table", None),
    ("hold", True, "override 'hold': 'hold' is a number (0.5), got True", None),
    ("M", 3, "override 'M': 'M' is a table ({'x': 8.0, 'y': 8.0}), got 3", None),
    ("sub.target", 1, "override 'sub.target': sub.target is bound by `with` in the including chart",
     "override the including chart's parameter instead"),
])
def test_bad_overrides(files, key, value, message, hint):
    with pytest.raises(SpecError) as err:
        statecharts.load(files, {"goal": 1, key: value})
    assert err.value.message == message and err.value.hint == hint


def test_override_errors_carry_the_config_line(files):
    overrides = statecharts.parse_yaml("goal: 1\nhld: 2\n", "trial.yaml")
    with pytest.raises(SpecError) as err:
        statecharts.load(files, overrides)
    assert str(err.value).startswith("trial.yaml:2:1: override 'hld'")


def test_include_needs_required_parameters(write):
    write("lib", LIB)
    write("sub", SUB)
    path = write("c", CHART.replace("    with: {target: goal}\n", ""))
    with pytest.raises(SpecError) as err:
        statecharts.load(path, {"goal": 1})
    assert err.value.message == "included chart 'sub' requires parameter 'target'"
    assert err.value.hint == "bind it: `with: {target: <expression>}`" and err.value.where.line == 11


def test_with_unknown_parameter(write):
    write("lib", LIB)
    write("sub", SUB)
    path = write("c", CHART.replace("{target: goal}", "{target: goal, targt: 1}"))
    with pytest.raises(SpecError) as err:
        statecharts.load(path, {"goal": 1})
    assert err.value.message == "`with`: 'sub' has no parameter 'targt'" and err.value.hint == "did you mean 'target'?"


def test_uses_must_be_a_library(write):
    write("sub", SUB.replace("uses: lib\n", ""))
    path = write("c", "statechart: c\nuses: sub\n")
    with pytest.raises(SpecError, match="`uses` takes a parameter library"):
        statecharts.load(path)


def test_include_of_a_library(write):
    write("lib", LIB)
    path = write("c", "statechart: c\ninitial: a\nstates:\n  a: {include: lib}\n")
    with pytest.raises(SpecError, match="is a parameter library, it has no states"):
        statecharts.load(path)


def test_include_resolves_relative_to_the_including_file(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "lib.yaml").write_text(LIB)
    (tmp_path / "sub" / "sub.yaml").write_text(SUB)
    (tmp_path / "c.yaml").write_text(CHART.replace("uses: lib", "uses: sub/lib.yaml").replace("include: sub",
                                                                                           "include: sub/sub.yaml"))
    spec = statecharts.load(tmp_path / "c.yaml", {"goal": 1})
    assert spec.states["inner"].include.spec.uses[0].file == str(tmp_path / "sub" / "lib.yaml")


@pytest.mark.parametrize("text, message", [
    ("- a\n- b\n", "a chart is a mapping starting with `statechart: <name>`"),
    ("doc: x\n", "missing `statechart: <name>`"),
    ("statechart: 1x\n", "chart name '1x' is not a name"),
    ("statechart: c\nparameters: {a: 'text'}\n", "parameter 'a': string is not a parameter value"),
    ("statechart: c\nparameters: {none: 1}\n", "parameter name 'none' is not a name"),
    ("statechart: c\ninitial: a\nstates:\n  a__b: {final: true}\n", "state name 'a__b' is not a name"),
    ("statechart: c\ninitial: a\nstates:\n  a: {final: maybe}\n", "`final` is true or false, got 'maybe'"),
    ("statechart: c\ninitial: a\nstates:\n  a: [1]\n", "state 'a' must be a mapping of state keys"),
    ("statechart: c\ninitial: a\nstates:\n  a: {transitions: [{when: flag}]}\n", "transition without `to`"),
    ("statechart: c\ninitial: a\nstates:\n  a: {with: {x: 1}}\n", "`with` without `include`"),
])
def test_structural_errors(write, text, message):
    with pytest.raises(SpecError) as err:
        statecharts.load(write("c", text))
    assert err.value.message.startswith(message) and err.value.where is not None


def test_loads_from_text():
    spec = statecharts.loads("statechart: c\ninitial: a\nstates:\n  a: {final: true}\n")
    assert spec.name == "c" and spec.states["a"].final


def test_an_initial_that_is_not_a_name_is_one_located_error():
    with pytest.raises(statecharts.SpecError, match="`initial` names a state, got list") as caught:
        statecharts.loads("statechart: t\ninitial: [a]\nstates: {a: {final: true}}\n", "t.yaml")
    assert caught.value.where.line == 2


# ---- one spelling per parameter: `chart.name` by the chart that declares it, bare for the trial's own chart


@pytest.mark.parametrize("key", ["hold", "c.hold"])
def test_the_own_charts_parameter_bare_or_by_its_chart(files, key):
    assert statecharts.load(files, {"goal": 1, key: 0.9}).parameters["hold"] == 0.9


@pytest.mark.parametrize("key", ["F_max", "lib.F_max"])
def test_a_library_parameter_bare_or_by_its_library_everywhere(files, key):
    spec = statecharts.load(files, {"goal": 1, key: 14.0})
    assert spec.parameters["F_max"] == spec.states["inner"].include.spec.parameters["F_max"] == 14.0


def test_an_included_charts_parameter_by_its_chart(files):
    spec = statecharts.load(files, {"goal": 1, "sub.odds.weak": 0.6, "sub.odds.strong": 0.4})
    assert spec.states["inner"].include.spec.parameters["odds"] == {"weak": 0.6, "strong": 0.4}


@pytest.mark.parametrize("key, message, hint", [
    ("sub.F_max", "override 'sub.F_max': 'sub' does not declare 'F_max'", "write 'lib.F_max' or 'F_max'"),
    ("c.F_max", "override 'c.F_max': 'c' does not declare 'F_max'", "write 'lib.F_max' or 'F_max'"),
    ("lib.hold", "override 'lib.hold': 'lib' does not declare 'hold'", "write 'c.hold' or 'hold'"),
    ("odds", "override 'odds': the trial's chart 'c' has no parameter 'odds'", "write 'sub.odds'"),
    ("odds.weak", "override 'odds.weak': the trial's chart 'c' has no parameter 'odds'", "write 'sub.odds'"),
    ("sbu.odds", "override 'sbu.odds': no such parameter in 'c'", "did you mean 'sub.odds'?"),
])
def test_any_other_spelling_is_an_error_that_names_the_right_one(files, key, message, hint):
    with pytest.raises(SpecError) as err:
        statecharts.load(files, {"goal": 1, key: 1.0})
    assert err.value.message == message and err.value.hint == hint


def test_the_accepted_keys_are_one_per_declaration_plus_the_bare_ones(files):
    spec = statecharts.load(files, {"goal": 1})
    assert statecharts.loader.override_keys(spec) == sorted([
        "F_max", "M", "on", "goal", "hold",  # bare: the trial's own chart
        "lib.F_max", "lib.M", "lib.on", "c.goal", "c.hold", "sub.odds"])  # sub.target is bound by `with`
