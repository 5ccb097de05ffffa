"""A scalar driver (`plant.kernel.driver`) runs its laws written in place: the same bits as calling them.

Each driver is compared with its own source run as written (`__wrapped__`, calling the laws) on
random inputs, NaN and infinities included; the rewriting itself is checked on small laws that
reassign a parameter, return early, or swap their outputs.
"""

from __future__ import annotations

import copy
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from proactive_hri.plant import kernel
from proactive_hri.plant.goals import GoalLayout
from proactive_hri.plant.humans.minjerk import MinJerk
from proactive_hri.plant.humans.model import HumanPartner
from proactive_hri.plant.humans.perception import Perception
from proactive_hri.plant.kernel import FLOATS, driver, law
from proactive_hri.plant.tray import TrayWorld
from proactive_hri.runtime.control.action_force import ActionForce
from proactive_hri.runtime.control.admittance import Admittance, AdmittanceGains
from proactive_hri.runtime.control.filters import WrenchFilter
from proactive_hri.runtime.control.safety import SafetySupervisor

ANY = st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, 1e-9, 1.0, -1.0]) | st.floats()
FINITE = st.floats(-10.0, 10.0)

# Every driver and the laws it must no longer call.
DRIVERS = {
    "Admittance.step": (Admittance.step, {"admit"}),
    "WrenchFilter.update": (WrenchFilter.update, {"section"}),
    "ActionForce.step": (ActionForce.step, {"approach"}),
    "SafetySupervisor.sample_ok": (SafetySupervisor.sample_ok, {"finite_sample", "stale"}),
    "GoalLayout.at_goal": (GoalLayout.at_goal, {"on_site"}),
    "GoalLayout.direction": (GoalLayout.direction, {"direction"}),
    "MinJerk.at": (MinJerk.at, {"target"}),
    "TrayWorld.step": (TrayWorld.step, {"handle", "hand_torque", "lever", "grip_wrench"}),
    "Perception.update": (Perception.update, {"felt_partner"}),
    "Perception.read": (Perception.read, {"goal_cosine"}),
    "HumanPartner.act": (HumanPartner.act, {"hand_point", "arm", "hand_wrench"}),
}


def _same(a, b) -> bool:
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or (a == b and math.copysign(1, a) == math.copysign(1, b))
    return a == b


@pytest.mark.parametrize("name", DRIVERS)
def test_a_driver_calls_none_of_its_laws(name):
    fn, laws = DRIVERS[name]
    assert fn.__wrapped__ is not fn
    called = set(fn.__code__.co_names)
    assert not called & laws, f"{name} still calls {sorted(called & laws)}"
    assert laws <= set(fn.__wrapped__.__code__.co_names)  # (the laws it was written with)
    inner = {n for n in called if getattr(fn.__globals__.get(n), "floats_tree", None) is not None}
    assert not inner, f"{name} still calls {sorted(inner)}, a law its laws call"


def _both(method, obj, *args):
    """(result, state) of the driver and of its source as written, each on its own copy of `obj`."""
    out = []
    for fn in (method, method.__wrapped__):
        mine = copy.deepcopy(obj)
        result = fn(mine, *args)
        out.append((result, {k: v for k, v in vars(mine).items()} if hasattr(mine, "__dict__") else None))
    return out


@settings(max_examples=100)
@given(st.lists(ANY, min_size=3, max_size=3), st.lists(ANY, min_size=3, max_size=3))
def test_the_admittance_written_in_place(velocity, wrench):
    adm = Admittance(AdmittanceGains((2.0, 2.0, 0.5), (20.0, 20.0, 2.0), (0.5, 0.5, 1.0), (2.0, 2.0, 4.0)), 0.002)
    adm.velocity = tuple(velocity)
    (a, sa), (b, sb) = _both(Admittance.step, adm, *wrench)
    assert _same(a, b) and _same(sa["velocity"], sb["velocity"])


@settings(max_examples=100)
@given(st.lists(ANY, min_size=3, max_size=3), st.lists(st.tuples(FINITE, FINITE, FINITE), min_size=1, max_size=3))
def test_the_filter_written_in_place(wrench, readings):
    f = WrenchFilter([(0.1, 0.2, 0.1, 1.0, -0.5, 0.2), (1.0, 2.0, 1.0, 1.0, -1.1, 0.3)])
    for i, reading in enumerate(readings):
        f.update(float(i), reading)
    (a, sa), (b, sb) = _both(WrenchFilter.update, f, 99.0, tuple(wrench))
    assert _same(a, b) and _same(sa["_state"], sb["_state"])


@settings(max_examples=100)
@given(ANY, ANY, st.booleans(), FINITE, st.sampled_from([None, 0, 1]))
def test_the_action_force_written_in_place(ux, uy, on_goal, magnitude, goal):
    force = ActionForce(0.2, 1.0, 10.0, 0.002)
    force.set_magnitude(magnitude), force.aim(goal)
    force.fx, force.fy = 0.3, -0.7
    (a, sa), (b, sb) = _both(ActionForce.step, force, ux, uy, on_goal)
    assert _same(a, b) and _same([sa[k] for k in ("fx", "fy", "ref_x", "ref_y")], [sb[k] for k in ("fx", "fy", "ref_x", "ref_y")])


@settings(max_examples=100)
@given(st.lists(ANY, min_size=12, max_size=12), st.booleans(), ANY)
def test_the_sample_check_written_in_place(values, new_reading, force_t):
    sample = (0.0, tuple(values[0:3]), tuple(values[3:6]), tuple(values[6:9]), tuple(values[9:12]), force_t)
    (a, sa), (b, sb) = _both(SafetySupervisor.sample_ok, SafetySupervisor(0.5, 0.1), 1.0, sample, new_reading)
    assert a == b and sa["reason"] == sb["reason"]


@settings(max_examples=100)
@given(ANY, ANY, st.integers(0, 2))
def test_the_goal_sites_written_in_place(x, y, goal):
    layout = GoalLayout()
    assert _same(layout.at_goal(x, y), GoalLayout.at_goal.__wrapped__(layout, x, y))
    assert _same(layout.direction(goal, x, y), GoalLayout.direction.__wrapped__(layout, goal, x, y))


@settings(max_examples=100)
@given(ANY, FINITE, st.floats(0.01, 5.0), st.tuples(FINITE, FINITE), st.tuples(FINITE, FINITE))
def test_the_plan_written_in_place(t, t0, duration, end, velocity):
    plan = MinJerk(t0, duration, (0.1, -0.2), end, velocity)
    assert _same(plan.at(t), MinJerk.at.__wrapped__(plan, t))


# ---- the rewriting itself ----

@law
def _reassigns(v, f, ops):
    v = v + f
    low = -1.0
    v = ops.clip(v, low, 1.0)
    return v, f


@law
def _returns_early(x, ops):
    if x > 0.0:
        return x
    y = x * 2.0
    return ops.positive(y)


@law
def _swapped(a, b):
    return b, a


class _Driven:
    def __init__(self):
        self.f = 0.25

    @driver
    def reassigning(self, v):
        v, g = _reassigns(v, self.f, FLOATS)
        return v + g

    @driver
    def early(self, x):
        out = _returns_early(x, FLOATS)
        return out

    @driver
    def swapping(self, a, b):
        a, b = _swapped(a, b)
        return a, b


@given(ANY)
def test_a_law_written_in_place_keeps_its_own_names_and_its_caller_s(v):
    d = _Driven()
    assert _same(d.reassigning(v), _Driven.reassigning.__wrapped__(d, v))
    assert _same(d.early(v), _Driven.early.__wrapped__(d, v))
    assert d.swapping(v, 1.0) == (1.0, v) or math.isnan(v)
    assert "_reassigns" not in _Driven.reassigning.__code__.co_names
    assert "_returns_early" not in _Driven.early.__code__.co_names


def test_a_law_reading_a_global_its_caller_lacks_is_refused():
    namespace = {"__name__": "elsewhere"}
    exec("def caller(x):\n    y = law_(x)\n    return y\n", namespace)
    namespace["law_"] = _reads_kernel_global
    with pytest.raises(TypeError, match="reads _TWO"):
        kernel._WriteInPlace(namespace).visit(kernel.ast.parse("def f(x):\n    y = law_(x)\n    return y\n"))


_TWO = 2.0


@law
def _reads_kernel_global(x):
    return x * _TWO


@settings(max_examples=100)
@given(st.lists(ANY, min_size=6, max_size=6), st.floats(0.001, 0.2), st.lists(FINITE, min_size=2, max_size=2))
def test_the_perception_written_in_place(values, dt, force):
    import numpy as np

    from proactive_hri.plant.humans.perception import Noise

    seen = Perception(GoalLayout().positions, 3.0, 0.5, 0.1, 0.5, 0.4, Noise(np.random.default_rng(1)))
    seen.px, seen.py = force
    (a, sa), (b, sb) = _both(Perception.update, seen, dt, *values)
    assert _same(a, b) and _same([sa["px"], sa["py"], sa["quiet_time"]], [sb["px"], sb["py"], sb["quiet_time"]])
    assert _same(sa["evidence"], sb["evidence"])


def test_compile_drivers_leaves_none_to_compile_at_first_use():
    """A real-time loop (the UR twin's) compiles every driver before its first period."""
    kernel.compile_drivers()
    waiting = [f"{d.owner.__qualname__}.{d.name}" for d in kernel._DRIVERS if isinstance(vars(d.owner)[d.name], driver)]
    assert not waiting, f"still to compile at their first use: {waiting}"
