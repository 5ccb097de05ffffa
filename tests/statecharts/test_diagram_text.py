"""Diagrams say what an include's `with:` binds, and no text of a chart can add a line of its own."""

from __future__ import annotations

import copy
import dataclasses
import re
import textwrap

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from proactive_hri import statecharts

from .conftest import VOCAB

SUB = """
statechart: sub
parameters: {target: null, wait: 2.0}
initial: carry
states:
  carry:
    transitions:
      - {to: there, when: near(target) and x > wait}
      - {to: late, after: wait}
  there: {final: true}
  late: {final: true}
"""

TOP = """
statechart: t
parameters: {home: g2, slow: 3.0}
initial: pick
states:
  pick:
    transitions:
      - {to: join, when: flag}
      - {to: track, when: not flag}
  join:
    include: sub
    with: {target: home, wait: slow * 2}
  track:
    include: sub
    with: {target: seen}
"""


def chart(write, vocab, top=TOP):
    write("sub", SUB)
    return statecharts.compile(statecharts.load(write("t", top)), vocab)


def test_a_binding_to_a_constant_is_drawn_as_its_value_in_the_included_guards(write, vocab):
    text = statecharts.mermaid(chart(write, vocab))
    assert "s_join__carry --> s_join__there : when near(home) and x #gt; (slow * 2)" in text
    assert "s_join__carry --> s_join__late : after (slow * 2) s" in text
    assert 'state "join (sub with target = home, wait = slow * 2)" as s_join' in text
    dot = statecharts.dot(chart(write, vocab))
    assert 'label="when near(home) and x > (slow * 2)"' in dot


def test_a_binding_to_an_input_stays_a_name_and_the_compound_says_what_it_holds(write, vocab):
    text = statecharts.mermaid(chart(write, vocab))
    assert "s_track__carry --> s_track__there : when near(target) and x #gt; wait" in text  # read on entry, not now
    assert 'state "track (sub with target = seen on entry)" as s_track' in text


def test_bindings_reach_through_nested_includes(write, vocab):
    write("mid", """
        statechart: mid
        parameters: {goal: null}
        initial: inner
        states:
          inner:
            include: sub
            with: {target: goal}
        """)
    top = TOP.replace("include: sub\n    with: {target: home, wait: slow * 2}", "include: mid\n    with: {goal: home}")
    text = statecharts.mermaid(chart(write, vocab, top))
    assert "s_join__inner__carry --> s_join__inner__there : when near(home) and x #gt; wait" in text
    assert 'state "inner (sub with target = home)" as s_join__inner' in text


def _structure(text: str) -> list[str]:
    return text.splitlines()


line_breaks = st.sampled_from(["\n", "\r", "\r\n", "\v", "\f", "\x1c", "\x85", "\u2028", "\u2029"])
docs = st.lists(st.text(max_size=12) | line_breaks, max_size=8).map("".join)


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    folder = tmp_path_factory.mktemp("charts")
    (folder / "sub.yaml").write_text(textwrap.dedent(SUB))
    (folder / "t.yaml").write_text(textwrap.dedent(TOP))
    return statecharts.compile(statecharts.load(folder / "t.yaml"), VOCAB)


@settings(max_examples=200, deadline=None)
@given(doc=docs)
def test_a_doc_of_any_text_is_one_comment_line_above_the_diagram(base, doc):
    plain = copy.copy(base)
    plain.spec = dataclasses.replace(base.spec, doc="")
    documented = copy.copy(base)
    documented.spec = dataclasses.replace(base.spec, doc=doc)
    lines = _structure(statecharts.mermaid(documented))
    if doc:
        assert lines[0] == "%% t: " + " ".join(doc.splitlines())
        lines = lines[1:]
    assert lines == _structure(statecharts.mermaid(plain))
    assert lines[0] == "stateDiagram-v2"


printable = st.text(st.characters(codec="utf-8", exclude_categories=("Cs", "Cc", "Zl", "Zp")), max_size=10)


@settings(max_examples=60, deadline=None)
@given(doc=st.lists(printable | st.just("\n"), max_size=6).map("".join))
def test_a_doc_read_from_the_file_keeps_the_diagram_whole(tmp_path_factory, doc):
    folder = tmp_path_factory.mktemp("charts")
    (folder / "sub.yaml").write_text(textwrap.dedent(SUB))
    path = folder / "t.yaml"
    path.write_text(yaml.safe_dump({"doc": doc}, allow_unicode=True) + textwrap.dedent(TOP).lstrip("\n"))
    text = statecharts.mermaid(statecharts.compile(statecharts.load(path), VOCAB))
    body = [line for line in text.splitlines() if not line.startswith("%% t:")]
    assert len(body) == len(text.splitlines()) - (1 if doc else 0)
    assert body[0] == "stateDiagram-v2"
    assert all(re.match(r"\s+(\[\*\]|state |s_|}|%%)", line) for line in body[1:]), body


def test_a_guard_written_over_lines_is_one_arrow_line(write, vocab):
    path = write("t", """
        statechart: t
        initial: a
        states:
          a:
            transitions:
              - to: b
                when: |-
                  (x > 1
                   and flag)
          b: {final: true}
        """)
    chart = statecharts.compile(statecharts.load(path), vocab)
    arrows = [line for line in statecharts.mermaid(chart).splitlines() if "s_a --> s_b" in line]
    assert arrows == ["  s_a --> s_b : when (x #gt; 1 and flag)"]
    assert '"s_a" -> "s_b" [label="when (x > 1 and flag)"];' in statecharts.dot(chart)
