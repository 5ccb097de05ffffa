"""Values too large for a message, and values a message must tell apart from their bound.

Whatever a user writes, a field's check returns located problems (never raises), quotes at most a
short excerpt of the value, and shows a number with every digit that tells it from the bound it broke.
"""

from __future__ import annotations

import math
import re

from hypothesis import given
from hypothesis import strategies as st

from proactive_hri.config import fields
from proactive_hri.config.source import SHOWN_CHARACTERS, parse_yaml, shown

BOUNDED = fields.Map(fields={
    "n": fields.Num(unit="s", above=0.0, maximum=0.5),
    "i": fields.Int(minimum=0, maximum=2**64 - 1),
    "k": fields.Str(enum=("sim", "ur")),
    "m": fields.Map(fields={"x": fields.Num()}),
})
# a message quotes a value in at most a few times SHOWN_CHARACTERS (keys and nesting included)
MESSAGE_BOUND = 6 * SHOWN_CHARACTERS + 400

values = st.recursive(
    st.none() | st.booleans() | st.integers(min_value=-16**5000, max_value=16**5000) | st.floats()
    | st.text(max_size=5000) | st.builds(lambda n: 16**n, st.integers(0, 5000)),
    lambda kids: st.lists(kids, max_size=300) | st.dictionaries(st.text(max_size=300), kids, max_size=50),
    max_leaves=400)


@given(key=st.sampled_from(["n", "i", "k", "m", "unknown" * 40]), value=values)
def test_a_check_quotes_a_short_excerpt_whatever_the_value(key, value):
    problems = fields.check(BOUNDED, {key: value})
    for problem in problems:
        assert len(problem.line()) < MESSAGE_BOUND, problem.line()[:300]


@given(digits=st.integers(4301, 20000))
def test_an_integer_too_long_to_print_is_shown_by_its_length(digits):
    text = shown(10 ** (digits - 1))
    assert re.fullmatch(r"an integer of about \d+ digits", text)
    assert abs(int(text.split()[4]) - digits) <= 1


@given(bound=st.floats(min_value=1e-300, max_value=1e300), ulps=st.integers(1, 10**6))
def test_a_number_just_past_its_bound_is_never_shown_as_the_bound(bound, ulps):
    value = bound
    for _ in range(min(ulps, 3)):
        value = math.nextafter(value, math.inf)
    value = max(value, bound * (1 + ulps * 1e-16))
    declared = fields.Num(maximum=bound)
    problems = fields.check(declared, value)
    assert len(problems) == 1
    shown_value = problems[0].message.rsplit("got ", 1)[1]
    assert float(shown_value) == value
    assert float(shown_value) != bound


def test_a_whole_file_given_as_a_mapping_is_quoted_not_echoed():
    text = "\n".join(f"user{i}:x:{i}:{i}::/home/user{i}:/bin/sh" for i in range(500))
    tree = parse_yaml(text, "passwd")
    problems = fields.check(fields.Map(fields={"seed": fields.Int()}), tree)
    assert problems and all(len(p.line()) < MESSAGE_BOUND for p in problems)
    assert "characters)" in problems[0].line()


from proactive_hri.statecharts import lint  # noqa: E402
from proactive_hri.runtime.control.vocabulary import ROBOT_VOCABULARY  # noqa: E402

CHART = """statechart: c
initial: a
states:
  a:
    transitions:
      - {to: done, after: 1}
  done: {final: true}
outcomes:
"""
BAD_RULES = {
    "class": "  - {class: sucess, reason: r}\n",
    "goal": "  - {goal: robott, class: success, reason: r}\n",
    "human": "  - {human: hrad, class: failure, reason: r}\n",
    "key": "  - {klass: abort, reason: r}\n",
    "reason": "  - {class: abort}\n",
    "item": "  - abort\n",
}
GOOD_RULE = "  - {class: success, reason: ok}\n"


@given(rules=st.lists(st.sampled_from(sorted(BAD_RULES)) | st.just("good"), min_size=1, max_size=6))
def test_every_bad_outcome_rule_is_reported_at_its_own_line(tmp_path_factory, rules):
    text = CHART + "".join(GOOD_RULE if r == "good" else BAD_RULES[r] for r in rules)
    path = tmp_path_factory.mktemp("chart") / "c.yaml"
    path.write_text(text)
    errors = [d for d in lint(path, ROBOT_VOCABULARY) if d.severity == "error"]
    bad_lines = [9 + i for i, r in enumerate(rules) if r != "good"]
    assert sorted(d.where.line for d in errors) == bad_lines, [str(d) for d in errors]


GUARDED = """statechart: c
parameters:
  limit: {limit}
initial: a
states:
  a:
    transitions:
      - {{to: done, when: {guard}}}
      - {{to: done, after: 2}}
  done: {{final: true}}
"""


@given(a=st.integers(-5, 5), b=st.integers(-5, 5), op=st.sampled_from(["<", "<=", ">", ">=", "==", "!="]),
       with_parameter=st.booleans(), with_input=st.booleans())
def test_a_guard_that_folds_to_false_is_a_warning(tmp_path_factory, a, b, op, with_parameter, with_input):
    guard = f"{'limit' if with_parameter else a} {op} {b}" + (" or stretch > 3" if with_input else "")
    path = tmp_path_factory.mktemp("chart") / "c.yaml"
    path.write_text(GUARDED.format(limit=a, guard=guard))
    diagnostics = lint(path, ROBOT_VOCABULARY)
    assert not [d for d in diagnostics if d.severity == "error"], [str(d) for d in diagnostics]
    never = [d for d in diagnostics if "is never true" in d.message]
    folds_false = not with_input and not eval(f"{a} {op} {b}")  # noqa: S307 - two integers and an operator
    assert len(never) == folds_false, [str(d) for d in diagnostics]
    assert all(d.where.line == 8 for d in never)
