"""One test per lint error (and the warnings): message and line."""

import pytest

from proactive_hri import statecharts

BASE = """
statechart: t
parameters:
  k: 2.0
initial: a
states:
  a:
    during: push(k)
    transitions:
      - to: b
        when: flag
  b:
    final: true
"""


def diagnostics(write, vocab, text, name="t"):
    return statecharts.lint(write(name, text), vocab)


def only_error(write, vocab, text):
    ds = [d for d in diagnostics(write, vocab, text) if d.severity == "error"]
    assert ds, "expected an error"
    return ds[0]


def test_clean_chart_has_no_diagnostics(write, vocab):
    assert diagnostics(write, vocab, BASE) == []


def test_yaml_syntax(write, vocab):
    d = only_error(write, vocab, "statechart: t\nstates:\n  a: {to: [\n")
    assert "YAML syntax" in d.message and d.where.line >= 3


def test_unknown_key_with_did_you_mean(write, vocab):
    d = only_error(write, vocab, BASE.replace("    transitions:", "    tranistions:"))
    assert d.message == "unknown key 'tranistions' in state 'a'"
    assert d.hint == "did you mean 'transitions'?" and d.where.line == 8


def test_unknown_key_in_a_transition(write, vocab):
    d = only_error(write, vocab, BASE.replace("        when: flag", "        wen: flag"))
    assert "unknown key 'wen' in a transition" in d.message and d.hint == "did you mean 'when'?"
    assert d.where.line == 10


def test_unknown_target(write, vocab):
    d = only_error(write, vocab, BASE.replace("to: b\n", "to: bb\n"))
    assert d.message == "unknown target state 'bb'" and d.hint == "did you mean 'b'?" and d.where.line == 9


def test_unknown_action(write, vocab):
    d = only_error(write, vocab, BASE.replace("  a:\n", "  a:\n    enter: [ackt]\n"))
    assert d.message == "unknown action 'ackt' in `ackt`" and d.hint == "did you mean 'act'?"
    assert d.where.line == 7 and d.where.col == 13


def test_unknown_input_or_parameter(write, vocab):
    d = only_error(write, vocab, BASE.replace("when: flag", "when: flagg"))
    assert "unknown name 'flagg'" in d.message and d.hint == "did you mean 'flag'?" and d.where.line == 10


def test_unknown_function(write, vocab):
    d = only_error(write, vocab, BASE.replace("when: flag", "when: nearr(1)"))
    assert "unknown function 'nearr'" in d.message and d.hint == "did you mean 'near'?"


def test_wrong_argument_type(write, vocab):
    d = only_error(write, vocab, BASE.replace("during: push(k)", "during: push(flag)"))
    assert "argument 'rate' of 'push' must be number, got bool" in d.message and d.where.line == 7


def test_wrong_argument_count(write, vocab):
    d = only_error(write, vocab, BASE.replace("during: push(k)", "during: 'push(k, 2)'"))
    assert "action 'push' takes 1 argument(s), got 2" in d.message and d.hint == "push(rate: number)"


def test_odds_must_sum_to_one(write, vocab):
    text = BASE.replace("  k: 2.0", "  k: 2.0\n  o: {a: 0.5, b: 0.4}").replace("  a:\n", "  a:\n    enter: pick(o)\n")
    d = only_error(write, vocab, text)
    assert "must be odds (a table of probabilities summing to 1), got a table of numbers" in d.message


def test_guard_must_be_boolean(write, vocab):
    d = only_error(write, vocab, BASE.replace("when: flag", "when: x + k"))
    assert d.message == "guard `x + k` must be bool, got number"


def test_expression_that_does_not_parse(write, vocab):
    d = only_error(write, vocab, BASE.replace("when: flag", "when: 'x >'"))
    assert "expression `x >` does not parse" in d.message and d.where.line == 10


@pytest.mark.parametrize("expr, what", [
    ("x.real > 0", "attribute access not allowed"),
    ("k[0] > 1", "subscripts not allowed"),
    ("__import__(1)", "names starting with '_' are not allowed"),
    ("'(lambda: 1) > 0'", "lambdas not allowed"),
    ("\"'a' == 'a'\"", "only numbers are literals"),
    ("'[x for x in k]'", "comprehensions not allowed"),
    ("x ** 2 > 1", "operator not allowed"),
    ("x in k", "comparison not allowed"),
    ("'True'", "write `true`, not `True`,"),
])
def test_expression_outside_the_whitelist(write, vocab, expr, what):
    d = only_error(write, vocab, BASE.replace("when: flag", f"when: {expr}"))
    assert what in d.message and d.where.line == 10


def test_missing_initial(write, vocab):
    text = BASE.replace("  a:\n", "  a:\n    states:\n      p: {transitions: [{to: b}]}\n")
    d = only_error(write, vocab, text)
    assert d.message == "state 'a' has sub-states but no `initial`" and d.hint == "add `initial: <one of p>`"
    assert d.where.line == 6


def test_missing_initial_at_the_top(write, vocab):
    d = only_error(write, vocab, BASE.replace("initial: a\n", ""))
    assert d.message == "the chart has sub-states but no `initial`" and d.where.line == 1


def test_unknown_initial(write, vocab):
    d = only_error(write, vocab, BASE.replace("initial: a", "initial: c"))
    assert d.message == "initial state 'c' of the chart is not one of its states" and d.where.line == 4


def test_duplicate_state(write, vocab):
    d = only_error(write, vocab, BASE + "  b:\n    final: true\n")
    assert d.message == "duplicate key 'b'" and d.where.line == 13


def test_unreachable_state(write, vocab):
    d = only_error(write, vocab, BASE + "  c:\n    transitions: [{to: b}]\n")
    assert d.message == "state 'c' is unreachable: no transition leads to it" and d.where.line == 13


def test_dead_end(write, vocab):
    d = only_error(write, vocab, BASE.replace("    final: true", "    enter: act"))
    assert d.message.startswith("state 'b' is a dead end") and d.where.line == 11


def test_transition_out_of_a_final_state(write, vocab):
    d = only_error(write, vocab, BASE.replace("    final: true", "    final: true\n    transitions: [{to: a, after: 1}]"))
    assert d.message == "final state 'b' has transitions" and d.where.line == 13


def test_eventless_cycle(write, vocab):
    text = BASE.replace("    final: true", "    transitions: [{to: a, when: x != 1}]\n  c:\n    final: true") \
        .replace("        when: flag", "        when: flag\n      - {to: c, after: 1}")
    d = only_error(write, vocab, text)
    assert d.message.startswith("eventless cycle a -> b -> a") and d.where.line == 9
    assert "after" in d.hint


def test_exclusive_guards_are_not_a_cycle(write, vocab):
    text = BASE.replace("    final: true", "    transitions: [{to: a, when: not flag}, {to: c, after: 1}]\n"
                                         "  c:\n    final: true")
    assert diagnostics(write, vocab, text) == []


def test_exclusive_comparisons_are_not_a_cycle(write, vocab):
    text = BASE.replace("when: flag", "when: x > k or flag and x > k").replace(
        "    final: true", "    transitions: [{to: a, when: x <= k}, {to: c, after: 1}]\n  c:\n    final: true")
    assert diagnostics(write, vocab, text) == []


def test_timer_cycle_is_fine(write, vocab):
    text = BASE.replace("    final: true", "    transitions: [{to: a, after: 0.5}, {to: c, when: x > 1}]\n"
                                         "  c:\n    final: true")
    assert diagnostics(write, vocab, text) == []


@pytest.mark.parametrize("after", ["0", "-1", "k - 2"])
def test_non_positive_timer(write, vocab, after):
    d = only_error(write, vocab, BASE.replace("when: flag", f"after: {after}"))
    assert "a timer must be positive" in d.message and d.where.line == 10


def test_timer_must_be_constant(write, vocab):
    d = only_error(write, vocab, BASE.replace("when: flag", "after: x"))
    assert "must be a constant" in d.message


def test_uses_cycle(write, vocab):
    write("lib", "statechart: lib\nuses: t\nparameters: {k: 1}\n")
    d = only_error(write, vocab, "statechart: t\nuses: lib\nparameters: {k: 1}\n")
    assert d.message == "cycle of uses/include: t.yaml -> lib.yaml -> t.yaml" and d.where.line == 2


def test_include_cycle(write, vocab):
    write("inner", "statechart: inner\ninitial: p\nstates:\n  p:\n    include: t\n")
    d = only_error(write, vocab, BASE.replace("    final: true", "    include: inner"))
    assert d.message == "cycle of uses/include: t.yaml -> inner.yaml -> t.yaml"
    assert d.where.file.endswith("inner.yaml") and d.where.line == 5  # the include that closes the cycle


def test_override_of_an_undeclared_parameter(write, vocab):
    path = write("t", BASE)
    ds = statecharts.lint(path, vocab, overrides={"kk": 3})
    assert ds[0].message == "override 'kk': no such parameter in 't'" and ds[0].hint == "did you mean 'k'?"


def test_unknown_uses(write, vocab):
    d = only_error(write, vocab, BASE.replace("parameters:", "uses: comon\nparameters:"))
    assert d.message.startswith("`uses: comon`: no such chart") and d.where.line == 2


def test_parameter_named_like_an_input(write, vocab):
    d = only_error(write, vocab, BASE.replace("  k: 2.0", "  k: 2.0\n  x: 1"))
    assert d.message == "parameter 'x' has the name of an input" and d.where.line == 4


def test_all_errors_are_reported_at_once(write, vocab):
    text = BASE.replace("when: flag", "when: flagg").replace("  b:\n", "  b:\n    enter: ackt\n")
    errors = [d for d in diagnostics(write, vocab, text) if d.severity == "error"]
    assert [d.where.line for d in errors] == [10, 12]


# ---------------------------------------------------------------- warnings

def test_warning_state_that_can_never_reach_a_final_state(write, vocab):
    text = BASE.replace("        when: flag", "        when: flag\n      - {to: c, when: x == 1}") + \
        "  c:\n    transitions: [{to: d, after: 1}]\n  d:\n    transitions: [{to: c, after: 1}]\n"
    ds = diagnostics(write, vocab, text)
    assert [(d.severity, d.where.line, d.message) for d in ds] == [
        ("warning", 14, "state 'c' can never reach a final state"),
        ("warning", 16, "state 'd' can never reach a final state")]


def test_warning_unused_parameter(write, vocab):
    ds = diagnostics(write, vocab, BASE.replace("  k: 2.0", "  k: 2.0\n  unused: 1"))
    assert [str(d).split(": ", 1)[1] for d in ds] == ["warning: parameter 'unused' is declared but never used (use it or remove it)"]


def test_cli_check_prints_one_line_per_diagnostic(write, vocab, capsys):
    bad = write("bad", BASE.replace("to: b\n", "to: bb\n").replace("statechart: t", "statechart: bad"))
    good = write("good", BASE.replace("statechart: t", "statechart: good"))
    assert statecharts.cli_check([good], vocab) == 0
    assert capsys.readouterr().out == ""
    assert statecharts.cli_check([good, bad], vocab) == 2
    out = capsys.readouterr().out.splitlines()
    assert out == [f"{bad}:9:9: unknown target state 'bb' (did you mean 'b'?)"]
