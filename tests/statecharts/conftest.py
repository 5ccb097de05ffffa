"""Fixtures for the framework's tests: a small robot-free vocabulary and chart writers."""

from __future__ import annotations

import textwrap

import pytest

from proactive_hri import statecharts
from proactive_hri.statecharts import ActionDecl, Arg, FunctionDecl, InputDecl, Vocabulary

VOCAB = Vocabulary.of(
    InputDecl("x", "number", "m"),
    InputDecl("flag", "bool"),
    InputDecl("seen", "goal"),
    FunctionDecl("near", (Arg("g", "goal"),), "bool"),
    FunctionDecl("gain", (Arg("k"),), "number"),
    ActionDecl("act"),
    ActionDecl("push", (Arg("rate"),)),
    ActionDecl("pick", (Arg("odds", "odds"),)),
    ActionDecl("point", (Arg("g", "goal"),)),
)


class Recorder:
    """Bindings for VOCAB that record every action call, with a settable clock."""

    def __init__(self, **inputs):
        self.t = 0.0
        self.calls: list[tuple] = []
        self.inputs = {"x": 0.0, "flag": False, "seen": None, **inputs}
        self.near_goal = None

    def bindings(self) -> statecharts.Bindings:
        def action(name):
            return lambda *args: self.calls.append((name, *args))

        functions = {"near": lambda g: g is not None and g == self.near_goal, "gain": lambda k: 2.0 * k}
        return statecharts.Bindings(self.inputs, {a: action(a) for a in VOCAB.actions}, functions, lambda: self.t)


@pytest.fixture
def vocab():
    return VOCAB


@pytest.fixture
def write(tmp_path):
    """write(name, yaml_text) -> path of tmp_path/name.yaml (text dedented)."""

    def _write(name: str, text: str):
        path = tmp_path / f"{name}.yaml"
        path.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
        return path

    return _write


@pytest.fixture
def build(write):
    """build(yaml_text, **overrides) -> (chart, Recorder, machine) for a chart named `t`."""

    def _build(text: str, overrides=None, **inputs):
        spec = statecharts.load(write("t", text), overrides)
        chart = statecharts.compile(spec, VOCAB)
        rec = Recorder(**inputs)
        return chart, rec, chart.start(rec.bindings())

    return _build


@pytest.fixture
def recorder():
    return Recorder


@pytest.fixture(scope="session")
def robot_vocabulary():
    """The robot's vocabulary, imported in this one place (its module may move)."""
    from proactive_hri.runtime.control.vocabulary import ROBOT_VOCABULARY

    return ROBOT_VOCABULARY
