"""The spec language's input boundary: names, goals, numbers, division, and hostile mutations of the
shipped charts, each rejected as `file:line:col: message` lines with exit 2, never a traceback."""

import io
import re
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from proactive_hri import statecharts
from proactive_hri.statecharts import ExpressionError, SpecError

BEHAVIOURS = Path(__file__).resolve().parents[2] / "behaviours"
LINE = re.compile(r"^\S+:\d+:\d+: ")


def check(paths, vocabulary):
    """Run `proactive check` in process: (exit code, stdout lines)."""
    out = io.StringIO()
    code = statecharts.cli_check([str(p) for p in paths], vocabulary, out=out)
    return code, out.getvalue().splitlines()


def only_error(path, vocabulary) -> str:
    code, lines = check([path], vocabulary)
    errors = [line for line in lines if ": warning: " not in line]
    assert code == 2 and len(errors) == 1, lines
    assert LINE.match(errors[0]), errors[0]
    return errors[0]


def chart(write, body: str, params: str = "{}"):
    return write("t", f"statechart: t\nparameters: {params}\ninitial: a\nstates:\n{body}")


A_TO_B = "  a: {{enter: [{enter}], transitions: [{{to: b, when: {when}}}]}}\n  b: {{final: true}}\n"


def a_to_b(write, when="flag", enter="act", params="{}"):
    return chart(write, A_TO_B.format(when=when, enter=enter), params)


# ---------------------------------------------------------------- identifiers


@pytest.mark.parametrize("yaml_name", ['"a\\n"', "|\n    a\n", '"a "', "'é'"])
def test_a_state_name_is_a_plain_name(write, vocab, yaml_name):
    path = write("t", f"statechart: t\ninitial: a\nstates:\n  ? {yaml_name}\n  : {{final: true}}\n  a: {{final: true}}\n")
    assert "is not a name" in only_error(path, vocab)


def test_chart_and_parameter_names_are_plain_names(write, vocab):
    assert "chart name" in only_error(write("t", 'statechart: "t\\n"\ninitial: a\nstates: {a: {final: true}}\n'), vocab)
    assert "parameter name" in only_error(a_to_b(write, params='{"k\\n": 1}'), vocab)
    assert "is a goal literal" in only_error(a_to_b(write, params="{g2: 1}"), vocab)


def test_full_width_names_in_an_expression_are_refused(write, vocab):
    line = only_error(a_to_b(write, when="ｆｌａｇ"), vocab)  # NFKC would read it as `flag`
    assert "non-ASCII character 'ｆ' (U+FF46) at column 1" in line and line.startswith(f"{write('t', '')}:")


# ---------------------------------------------------------------- goals


@pytest.mark.parametrize("enter, message", [
    ("point(0.5)", "argument 'g' of 'point' must be goal, got number"),
    ("point(1)", "argument 'g' of 'point' must be goal, got number"),
    ("point(flag)", "argument 'g' of 'point' must be goal, got bool"),
    ("push(g1)", "argument 'rate' of 'push' must be number, got goal"),
    ("pick(g1)", "argument 'odds' of 'pick' must be odds"),
    ("push(flag)", "argument 'rate' of 'push' must be number, got bool"),
    ("point(g0)", "'g0' in `point(g0)` is not a goal literal"),
])
def test_arguments_are_checked_for_every_type(write, vocab, enter, message):
    assert message in only_error(a_to_b(write, enter=enter), vocab)


@pytest.mark.parametrize("when", ["seen == 5", "5 != seen", "x == g1", "seen < g2", "seen + 1 > 0"])
def test_goals_and_numbers_do_not_mix(write, vocab, when):
    assert ":6:" not in only_error(a_to_b(write, when=when), vocab)  # located on the guard's line (5)


@pytest.mark.parametrize("when", ["seen == g2", "seen != none", "near(g3)", "seen == target", "near(target)"])
def test_goal_comparisons_and_literals(write, vocab, when):
    path = a_to_b(write, when=when, enter="point(target)", params="{target: g1}")
    assert check([path], vocab)[0] == 0


def test_goal_literals_compile_to_indices_and_are_exposed(write, vocab, recorder):
    spec = statecharts.load(a_to_b(write, when="seen == g3", enter="point(target)", params="{target: g2}"))
    chart = statecharts.compile(spec, vocab)
    assert chart.max_goal == 2 and sorted(chart.goal_literals) == [1, 2]
    assert chart.goal_literals[1].line == 2 and chart.goal_literals[2].line == 5
    rec = recorder(seen=2)
    m = chart.start(rec.bindings())
    assert rec.calls == [("point", 1)]
    m.tick()
    assert m.done


def test_a_parameter_used_as_a_goal_takes_goals(write, vocab):
    text = "  a: {enter: [point(target)], transitions: [{to: b, when: flag}]}\n  b: {final: true}\n"
    path = chart(write, text, "{target: null}")
    for good in (0, 2, "g1", "none"):
        statecharts.compile(statecharts.load(path, {"target": good}), vocab)
    for bad in (0.5, -1):
        with pytest.raises(SpecError, match="is a goal"):
            statecharts.compile(statecharts.load(path, {"target": bad}), vocab)
    assert "must be goal, got number" in only_error(chart(write, text, "{target: 1}"), vocab)


def test_a_number_bound_by_with_to_a_goal_parameter(write, vocab):
    write("sub", "statechart: sub\nparameters: {target: null}\ninitial: go\nstates:\n"
                 "  go: {enter: point(target), transitions: [{to: end, when: flag}]}\n  end: {final: true}\n")
    path = write("t", "statechart: t\ninitial: a\nstates:\n  a: {include: sub, with: {target: 0.5}}\n")
    assert "sub.target is goal, got number" in only_error(path, vocab)


def test_shipped_charts_bind_goal_parameters_from_the_trial(robot_vocabulary):
    for name in ("kcg", "hard", "soft"):
        spec = statecharts.load(BEHAVIOURS / f"{name}.yaml", {"robot_goal": 1})
        chart = statecharts.compile(spec, robot_vocabulary)
        assert chart.max_goal == 1  # the goal the trial bound, which its layout must have
        with pytest.raises(SpecError, match="is a goal"):
            statecharts.compile(statecharts.load(BEHAVIOURS / f"{name}.yaml", {"robot_goal": 0.5}), robot_vocabulary)


# ---------------------------------------------------------------- numbers


@pytest.mark.parametrize("params", ["{k: .nan}", "{k: .inf}", "{k: -.inf}", "{k: 1e999}", "{k: 1e10}",
                                    "{k: {a: 0.5, b: .nan}}", "{k: [1, .inf]}", "{k: [a, 'b c']}"])
def test_parameters_are_finite(write, vocab, params):
    assert ":2:" in only_error(a_to_b(write, when="x > 0", params=params), vocab)


@pytest.mark.parametrize("after", [".nan", ".inf", "-1", "0", "1e999", "1e12"])
def test_timers_are_finite_and_positive(write, vocab, after):
    path = chart(write, f"  a: {{transitions: [{{to: b, after: {after}}}]}}\n  b: {{final: true}}\n")
    assert ":5:" in only_error(path, vocab)


@pytest.mark.parametrize("when", ["x > 1e999", "x < -1e999", "x > 1e10", "x > inf", "x > nan", "x / 0 > 1",
                                  "x > 1e300 * 1e300"])
def test_constants_in_expressions(write, vocab, when):
    assert ":5:" in only_error(a_to_b(write, when=when), vocab)


def test_an_override_is_finite(write, vocab):
    with pytest.raises(SpecError, match="finite"):
        statecharts.load(a_to_b(write, when="x > k", params="{k: 1}"), {"k": float("nan")})


def test_division_by_a_running_zero_is_a_located_error(write, vocab, recorder):
    path = chart(write, "  a: {during: push(1 / x), transitions: [{to: b, when: x > 5}]}\n  b: {final: true}\n")
    chart_ = statecharts.compile(statecharts.load(path), vocab)
    rec = recorder(x=2.0)
    m = chart_.start(rec.bindings())
    m.tick()
    assert rec.calls[-1] == ("push", 0.5)
    rec.inputs["x"] = 0.0
    with pytest.raises(ExpressionError) as err:
        m.tick()
    assert str(err.value) == f"{path}:5:15: division by zero in `1 / x`" and err.value.text == "1 / x"
    assert isinstance(err.value, statecharts.SourceError)


# ---------------------------------------------------------------- hostile mutations of the shipped charts

CHARTS = sorted(p for p in BEHAVIOURS.glob("*.yaml") if not p.name.endswith(".props.yaml"))  # not properties
NAMES = [p.stem for p in CHARTS]
TEXTS = {name: (BEHAVIOURS / f"{name}.yaml").read_text() for name in NAMES}
VALUES = [".nan", ".inf", "-.inf", "1e999", "1e300", "-1", "0", "true", "null", "[]", "{}", "'x'", "g0", "g1",
          "ｓｔｒｅｔｃｈ", '"idle\\n"', "*undefined", "&a [1, *a]", "!!binary aGk=", "!!set {a}", "0.5", "aim(0.5)",
          "aim(1)", "intent == 5", "stretch / 0 > 1"]


@st.composite
def hostile(draw):
    name = draw(st.sampled_from(NAMES))
    lines = TEXTS[name].splitlines()
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(lines) - 1))
        op = draw(st.sampled_from(["delete", "value", "duplicate_key", "alias", "rename"]))
        line = lines[i]
        if op == "delete" and len(lines) > 1:
            del lines[i]
        elif op == "value" and ": " in line:
            key, _, _ = line.partition(": ")
            lines[i] = f"{key}: {draw(st.sampled_from(VALUES))}"
        elif op == "duplicate_key" and ": " in line and not line.lstrip().startswith(("-", "#")):
            lines.insert(i + 1, line)
        elif op == "alias":
            lines[i:i] = ["x0: &x0 [a, a, a, a, a, a, a, a, a, a]"] + [
                f"x{k}: &x{k} [" + ", ".join([f"*x{k - 1}"] * 10) + "]" for k in range(1, 6)]
        elif op == "rename" and line.startswith("  ") and line.rstrip().endswith(":"):
            lines[i] = line.replace(line.strip()[:-1], draw(st.sampled_from(["ｉｄｌｅ", "g1", "a b", "1x"])), 1)
    return name, "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def shipped(tmp_path_factory):
    """A copy of behaviours/ to mutate one chart at a time."""
    folder = tmp_path_factory.mktemp("behaviours")
    for path in BEHAVIOURS.glob("*.yaml"):
        shutil.copy(path, folder / path.name)
    return folder


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(hostile())
def test_hostile_mutations_are_located_lines_or_pass(shipped, robot_vocabulary, mutation):
    name, text = mutation
    path = shipped / f"{name}.yaml"
    path.write_text(text, encoding="utf-8")
    try:
        code, lines = check([path], robot_vocabulary)  # a traceback would fail the test here
    finally:
        shutil.copy(BEHAVIOURS / f"{name}.yaml", path)
    assert code in (0, 2)
    for line in lines:
        assert LINE.match(line) and "Traceback" not in line, line
    if code == 2:
        assert any(": warning: " not in line for line in lines)


def test_the_shipped_charts_check_clean(robot_vocabulary):
    code, lines = check(CHARTS, robot_vocabulary)
    assert code == 0 and not [line for line in lines if ": warning: " not in line]


def test_cli_check_on_a_billion_laughs_file(write, vocab):
    text = "statechart: t\n" + "x0: &x0 [" + ", ".join(["lol"] * 9) + "]\n" + "".join(
        f"x{k}: &x{k} [" + ", ".join([f"*x{k - 1}"] * 9) + "]\n" for k in range(1, 10))
    assert "aliases expand to more than" in only_error(write("t", text), vocab)


def test_cli_check_on_a_deep_file(write, vocab):
    assert "nested deeper than" in only_error(write("t", "statechart: t\nstates: " + "[" * 100_000), vocab)
