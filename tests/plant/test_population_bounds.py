"""A population's subjects are checked without drawing each one where the distributions' bounds
prove them valid; the shortcut never accepts a population that drawing every subject refuses."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from proactive_hri.plant.humans import HumanConfigError, Population
from proactive_hri.plant.humans.params import DECLARED
from proactive_hri.config.source import load_yaml
from proactive_hri.runtime.partner_files import plain_sources  # the sources as the runtime hands a population on

SHIPPED = plain_sources(load_yaml(Path(__file__).resolve().parents[2] / "specs" / "humans" / "population.yaml"))


def _plain(tree):
    return {k: _plain(v) for k, v in tree.items()} if isinstance(tree, dict) else tree


def _entries(name):
    d = DECLARED[name]
    span = d.high - d.low
    number = st.floats(d.low - 0.2 * span, d.high + 0.2 * span, allow_nan=False)
    bounded = st.tuples(number, number).map(sorted)
    return st.one_of(
        number.map(lambda v: {"dist": "fixed", "value": v}),
        bounded.map(lambda b: {"dist": "uniform", "low": b[0], "high": b[1]}),
        st.tuples(number, st.floats(0, span), st.none() | bounded).map(
            lambda t: {"dist": "normal", "mean": t[0], "sd": t[1], **({"low": t[2][0], "high": t[2][1]} if t[2] else {})}),
        st.tuples(st.floats(1e-3, max(d.high, 1e-3)), st.floats(1.0, 2.0), st.none() | bounded, st.booleans()).map(
            lambda t: {"dist": "lognormal", "median": t[0], "gsd": t[1],
                       **({"low": t[2][0], "high": t[2][1]} if t[2] else {"high": t[0] * 3} if t[3] else {})}),
    )


class _Exhaustive(Population):
    def _every_draw_valid(self) -> bool:
        return False


@settings(max_examples=60, deadline=None)
@given(data=st.data(), names=st.lists(st.sampled_from(sorted(DECLARED)), min_size=1, max_size=4, unique=True))
def test_the_bounds_shortcut_accepts_only_what_drawing_every_subject_accepts(data, names):
    spec = copy.deepcopy(_plain(SHIPPED))
    spec["size"] = 30
    for name in names:
        unit = spec["parameters"][name]["unit"]
        spec["parameters"][name] = {**data.draw(_entries(name)), "unit": unit, "source": "test"}

    def outcome(cls):
        try:
            cls(spec)
        except HumanConfigError:
            return False
        return True

    probe = Population.__new__(Population)
    probe.parameters = spec["parameters"]
    try:
        shortcut = probe._every_draw_valid()
    except (KeyError, TypeError):
        return  # an entry the entry checks refuse before any draw
    if shortcut:
        assert outcome(_Exhaustive), "the shortcut accepted a population with an invalid subject"
    assert outcome(Population) == outcome(_Exhaustive)


def test_the_largest_population_of_bounded_draws_is_checked_without_drawing_it():
    spec = {**_plain(SHIPPED), "size": 10_000}
    population = Population(spec)
    assert population.size == 10_000 and len(population._drawn) == 0  # no subject was drawn to check it


def test_an_unbounded_draw_is_checked_subject_by_subject():
    spec = copy.deepcopy(_plain(SHIPPED))
    spec["size"] = 200
    spec["parameters"]["reaction_time"] = {"dist": "normal", "mean": 1.9, "sd": 0.5, "unit": "s", "source": "test"}
    with pytest.raises(HumanConfigError, match="reaction_time"):
        Population(spec)
