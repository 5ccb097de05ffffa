"""The located YAML reader against hostile files: duplicates, aliases, depth, size, YAML 1.2 scalars."""

import math
import time

import pytest
from hypothesis import given, strategies as st

from proactive_hri.config import source
from proactive_hri.config.fields import Free, require
from proactive_hri.config.source import LocDict, SourceError, Where, finite_number, parse_yaml, read_source


@pytest.fixture(params=["libyaml", "python"], autouse=True)
def loader(request, monkeypatch):
    """Every test runs with libyaml's parser (the default, PyYAML's on errors) and with PyYAML's alone."""
    if request.param == "python":
        monkeypatch.setattr(source, "_Loader", source._PyLoader)


def error(text: str) -> SourceError:
    with pytest.raises(SourceError) as err:
        parse_yaml(text, "f.yaml")
    assert str(err.value).startswith(f"f.yaml:{err.value.where.line}:{err.value.where.col}: ")
    assert "\n" not in str(err.value)
    return err.value


def nested(depth: int, leaf: str = "1") -> str:
    """{k0: {k1: ... leaf}} written in block style, `depth` mappings deep."""
    return "".join(f"{'  ' * i}k{i}:\n" for i in range(depth - 1)) + f"{'  ' * (depth - 1)}k{depth - 1}: {leaf}\n"


@pytest.mark.parametrize("depth", [1, 2, 5, 20])
def test_duplicate_keys_are_rejected_at_every_level(depth):
    text = nested(depth, "{a: 1, a: 2}")
    err = error(text)
    assert err.message == "duplicate key 'a'"
    assert (err.where.line, err.where.col) == (depth, 2 * (depth - 1) + len(f"k{depth - 1}: ") + len("{a: 1, ") + 1)


def test_duplicate_keys_in_lists_and_json():
    assert error("a:\n  - b: 1\n    c: 2\n    b: 3\n").where == Where("f.yaml", 4, 5)
    assert error('{"x": [{"y": 1, "y": 2}]}').message == "duplicate key 'y'"


def billion_laughs() -> str:
    lines = ['l0: &l0 ["' + "ha" * 40 + '"' + (', "' + "ha" * 40 + '"') * 8 + "]"]
    for i in range(1, 10):
        lines.append(f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


def test_billion_laughs_is_one_line_and_quick():
    text = billion_laughs()
    assert 1000 < len(text.encode()) < 1500
    t0 = time.process_time()
    err = error(text)
    assert time.process_time() - t0 < 30  # a guard against the exponential case, not a benchmark
    assert f"aliases expand to more than {source.MAX_ALIAS_NODES} nodes" in err.message


def test_a_few_aliases_are_fine():
    data = parse_yaml("a: &x {b: 1, c: [1, 2]}\nd: *x\ne: *x\n")
    assert data["d"] == data["e"] == {"b": 1, "c": [1, 2]}


def test_recursive_alias():
    assert "recursive alias" in error("a: &x [1, *x]\n").message


def test_alias_chains_count_towards_depth():
    text = "a0: &a0 [1]\n" + "".join(f"a{i}: &a{i} [*a{i - 1}]\n" for i in range(1, source.MAX_DEPTH + 5))
    assert "nests deeper than" in error(text).message


@pytest.mark.parametrize("text", ["[" * 100_000 + "]" * 100_000, '{"a": ' * 100_000 + "1" + "}" * 100_000,
                                  nested(source.MAX_DEPTH + 1), "- " * 5000 + "1"])
def test_deep_nesting_is_one_line(text):
    assert f"nested deeper than {source.MAX_DEPTH} levels" in error(text).message


def test_nesting_up_to_the_bound_is_fine():
    data = parse_yaml(nested(source.MAX_DEPTH))
    for i in range(source.MAX_DEPTH - 1):
        data = data[f"k{i}"]
    assert data == {f"k{source.MAX_DEPTH - 1}": 1}


def test_size_bound(tmp_path):
    path = tmp_path / "big.yaml"
    path.write_text("a: " + "x" * source.MAX_BYTES, encoding="utf-8")
    with pytest.raises(SourceError) as err:
        read_source(path)
    assert err.value.where == Where(str(path), 1, 1) and "larger than" in err.value.message
    assert "the reader accepts at most" in error("a: " + "x" * source.MAX_BYTES).message


@pytest.mark.parametrize("text, value", [
    ("on", "on"), ("off", "off"), ("yes", "yes"), ("no", "no"), ("true", True), ("False", False),
    ("010", 10), ("0o10", 8), ("0x1F", 31), ("-7", -7), ("1_000", "1_000"), ("12:30", "12:30"),
    ("1e9", 1e9), ("1.5e-3", 1.5e-3), (".5", 0.5), ("1.2.3", "1.2.3"), ("2001-12-14", "2001-12-14"),
    ("=", "="), ("~", None), ("null", None), ("", None),
])
def test_yaml_12_core_scalars(text, value):
    assert parse_yaml(f"a: {text}\n")["a"] == value


@pytest.mark.parametrize("text", [".nan", ".inf", "-.Inf", "1e999", "-1e999"])
def test_non_finite_numbers_load_as_floats_and_the_helpers_reject_them(text):
    data = parse_yaml(f"a: {{b: [1, {text}]}}\n", "f.yaml")
    value = data["a"]["b"][1]
    assert isinstance(value, float) and not math.isfinite(value)
    with pytest.raises(SourceError) as err:
        require(Free(), data)
    assert err.value.where == Where("f.yaml", 1, 12) and "finite" in err.value.message
    with pytest.raises(SourceError):
        finite_number(value, Where("f.yaml", 1, 12), "b")


def test_finite_number():
    w = Where("f.yaml", 3, 4)
    assert finite_number(2.5, w) == 2.5
    for bad in (True, "1", None, [1]):
        with pytest.raises(SourceError, match="must be a number"):
            finite_number(bad, w)
    with pytest.raises(SourceError, match="beyond the limit") as err:
        finite_number(1e13, w, "F_max", limit=1e12)
    assert err.value.where == w


@pytest.mark.parametrize("text, what", [
    ("a: !!set {x, y}", "tag"), ("a: !!binary aGVsbG8=", "tag"), ("a: !!python/object:os.system x", "tag"),
    ("a: !!int abc", "not an integer"), ("a: !!float abc", "not a number"), ("a: !!bool yes", "not a boolean"),
    ("b: &b {x: 1}\na: {<<: *b, y: 2}", "merge keys"), ("a: " + "9" * 5000, "digits"),
    ("? [1, 2]\n: x", "plain value"),
])
def test_unusual_yaml_is_a_located_error(text, what):
    assert what in error(text).message


def test_values_have_positions():
    data = parse_yaml("a: 1\nb:\n  c:   x\nd: [1, 2]\n", "f.yaml")
    assert data.value_at("a") == Where("f.yaml", 1, 4)
    assert data["b"].value_at("c") == Where("f.yaml", 3, 8)
    assert data["d"].at(1) == Where("f.yaml", 4, 8)
    plain = LocDict({"k": 1})
    plain.where, plain.key_where = Where("g", 1, 1), {}
    assert plain.value_at("k") == Where("g", 1, 1)  # a mapping built in code falls back to its own position


def test_json_surrogate_pairs():
    assert parse_yaml('"\\ud83d\\ude00"') == "\U0001F600"
    assert "unpaired surrogate" in error('"\\ud83d"').message


@given(st.recursive(st.none() | st.booleans() | st.integers() | st.text(max_size=5)
                    | st.floats(allow_nan=False, allow_infinity=False),
                    lambda kids: st.lists(kids, max_size=3) | st.dictionaries(st.text(max_size=3), kids, max_size=3),
                    max_leaves=20))
def test_json_round_trips(value):
    import json
    assert parse_yaml(json.dumps(value)) == value
