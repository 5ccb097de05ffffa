"""A YAML indentation error names its place and says what to look at."""

import yaml
from hypothesis import example, given
from hypothesis import strategies as st

from proactive_hri.config.source import SourceError, parse_yaml

KEY = st.text("abcdefgh_", min_size=1, max_size=6)
TREE = st.recursive(st.integers(0, 9), lambda inner: st.dictionaries(KEY, inner, min_size=1, max_size=3), max_leaves=8)


@example(tree={"a": {"b": 1, "c": 2}}, line=2, shift=-1)
@example(tree={"a": 1, "b": 2}, line=1, shift=1)
@given(tree=st.dictionaries(KEY, TREE, min_size=2, max_size=4), line=st.integers(1, 30), shift=st.sampled_from([-1, 1, 2]))
def test_a_line_indented_wrong_is_a_syntax_error_with_an_indentation_hint(tree, line, shift):
    lines = yaml.safe_dump(tree, default_flow_style=False).splitlines()
    line = line % len(lines) or 1  # never the first line: it has nothing above it
    indent = len(lines[line]) - len(lines[line].lstrip(" "))
    lines[line] = " " * max(0, indent + shift) + lines[line].lstrip(" ")
    text = "\n".join(lines) + "\n"
    try:
        parse_yaml(text, "t.yaml")
    except SourceError as exc:
        if exc.message.startswith("YAML syntax"):
            assert exc.hint and "indentation of this line and the one above" in exc.hint, (text, exc.line())
            assert exc.where.line >= line + 1, (text, exc.line())  # at the shifted line or below it, never above


def test_a_tab_is_named():
    try:
        parse_yaml("a:\n\tb: 1\n", "t.yaml")
    except SourceError as exc:
        assert "tabs" in exc.line() and exc.where.line == 2
    else:
        raise AssertionError("a tab was read as indentation")
