"""Every law of the kernel gives the same bits on one trial's floats and on arrays over trials.

Each law is drawn random inputs, NaN and infinities included where its drivers may meet them; it
is run once per element on floats (its float form, `law.floats`, where plant/kernel.py compiles one)
and once on the arrays (`ARRAYS`), and every element
of every output must be the same float, bit for bit (NaN matches NaN). A failure names the law.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from proactive_hri.plant import goals, tray
from proactive_hri.plant.humans import minjerk, model, perception, restart
from proactive_hri.plant.kernel import ARRAYS, FLOATS
from proactive_hri.runtime.control import action_force, admittance, filters, interface, loop, safety
from proactive_hri.runtime.intent import recognizer
from proactive_hri.runtime.intent.features import goal_features

EDGES = st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, 1e-9, -1e-9, 1e-300, 5e-324, 1.0, -1.0])
ANY = EDGES | st.floats(allow_nan=True, allow_infinity=True)  # the edges often: laws branch on them
FINITE = st.floats(-1e6, 1e6)
POSITIVE = st.floats(1e-6, 1e6)
SMALL = st.floats(-2.0, 2.0)
FLAG = st.booleans()
GOAL = st.integers(-1, 3)  # a goal's index, -1: none


def _finite_sample(px, py, pyaw, vx, vy, wz, r0, r1, r2, h0, h1, h2, new_reading, ops):
    law = safety.finite_sample.floats if ops is FLOATS else safety.finite_sample
    return law((px, py, pyaw), (vx, vy, wz), (r0, r1, r2), (h0, h1, h2), new_reading, ops)


def _score(b, w0, w1, w2, x0, x1, x2, ops):
    if ops is FLOATS:
        return recognizer.score(b, (w0, w1, w2), (x0, x1, x2))
    return recognizer.score(b, np.array([w0, w1, w2]), np.array([x0, x1, x2]), ARRAYS)  # (the engine's shapes)


def _tally(e0, e1, e2, ops):
    if ops is FLOATS:
        return interface.tally.floats([e0, e1, e2], FLOATS)  # one trial's evidence per goal
    return interface.tally(np.array([e0, e1, e2]), ARRAYS)  # (goals, trials), as the engine holds it


TIES = st.sampled_from([0.0, 0.02, 0.04]) | ANY  # equal values often: the first of equals is the likeliest


def _likeliest(v0, v1, v2, ops):
    if ops is FLOATS:
        return recognizer.likeliest.floats([v0, v1, v2], FLOATS)
    return recognizer.likeliest(np.array([v0, v1, v2]), ARRAYS)


def _decision(s0, s1, s2, fx, fy, idle2, ops):
    if ops is FLOATS:
        return recognizer.decision.floats([s0, s1, s2], fx, fy, idle2, FLOATS)
    return recognizer.decision(np.array([s0, s1, s2]), fx, fy, idle2, ARRAYS)


def _arm(t, cx, cy, vx, vy, t0, duration, x0, y0, dx, dy, wx, wy, planned, *others):
    """`model.arm` with its plan's fields drawn as numbers: one MinJerk's on floats (no plan at all
    where not `planned`, as HumanPartner.act has it), the batch's columns of them on arrays;
    `others`: its arguments after `planned`, `ops` last."""
    plan = SimpleNamespace(t0=t0, duration=duration, x0=x0, y0=y0, dx=dx, dy=dy, wx=wx, wy=wy)
    if others[-1] is FLOATS:
        return model.arm.floats(t, cx, cy, vx, vy, plan if planned else None, planned, *others)
    return model.arm(t, cx, cy, vx, vy, plan, planned, *others)


# (law, its inputs, whether it takes `ops`)
LAWS = {
    "admittance.admit": (admittance.admit, (ANY, ANY, POSITIVE, POSITIVE, POSITIVE, POSITIVE, POSITIVE), True),
    "admittance.toward": (admittance.toward, (ANY, ANY, POSITIVE, POSITIVE), True),
    "action_force.approach": (action_force.approach, (ANY, ANY, POSITIVE), False),
    "filters.section": (filters.section, (ANY, FINITE, FINITE, SMALL, SMALL, SMALL, SMALL, SMALL), False),
    "safety.finite_sample": (_finite_sample, (ANY,) * 12 + (FLAG,), True),
    "safety.stale": (safety.stale, (ANY, ANY, POSITIVE), False),
    "safety.ramp": (safety.ramp, (ANY, ANY, POSITIVE), True),
    "safety.at_rest": (safety.at_rest, (ANY, ANY, POSITIVE), False),
    "goals.on_site": (goals.on_site, (ANY, ANY, FINITE, FINITE, POSITIVE), False),
    "goals.direction": (goals.direction, (FINITE, FINITE, ANY, ANY), True),
    "features.goal_features": (goal_features, (ANY, ANY, ANY, ANY, ANY, ANY, FINITE, FINITE), True),
    "recognizer.score": (_score, (FINITE,) * 4 + (ANY,) * 3, True),
    "recognizer.likeliest": (_likeliest, (TIES,) * 3, True),
    "recognizer.decision": (_decision, (TIES,) * 3 + (ANY, ANY, POSITIVE), True),
    "tray.lever": (tray.lever, (ANY, ANY, FINITE), False),
    "tray.handle": (tray.handle, (ANY,) * 7 + (FINITE,), False),
    "tray.hand_torque": (tray.hand_torque, (ANY,) * 5, False),
    "tray.reading_due": (tray.reading_due, (ANY, ANY), False),
    "tray.grip_wrench": (tray.grip_wrench, (POSITIVE, POSITIVE, POSITIVE) + (ANY,) * 13, False),
    "minjerk.quintic": (minjerk.quintic, (ANY,) * 7 + (POSITIVE,), False),
    "minjerk.target": (minjerk.target, (ANY, ANY, POSITIVE) + (ANY,) * 6, True),
    "model.hand_point": (model.hand_point, (ANY,) * 8, False),
    "model.impedance": (model.impedance, (ANY,) * 8 + (POSITIVE, POSITIVE), False),
    "model.onto": (model.onto, (ANY, ANY, POSITIVE, POSITIVE), False),
    "model.lag": (model.lag, (ANY,) * 6, True),
    "model.push_used": (model.push_used, (ANY, ANY, ANY, POSITIVE), True),
    "model.pushed": (model.pushed, (ANY,) * 3 + (FINITE,) * 4, True),
    "model.walking": (model.walking, (ANY, POSITIVE), False),
    "model.ripple": (model.ripple, (FINITE,) * 4 + (POSITIVE,), True),
    "model.wrist": (model.wrist, (ANY,) * 4, False),
    # t, the hand (cx, cy, vx, vy), the plan (t0, duration, x0, y0, dx, dy, wx, wy), planned, behind, aside, push,
    # stiffness, damping, the drag, limit, limit_max, the lead goal
    "model.arm": (_arm, (SMALL | ANY,) + (ANY,) * 4 + (SMALL | ANY, POSITIVE) + (ANY,) * 6 + (FLAG,) + (ANY,) * 3
                  + (POSITIVE, POSITIVE, ANY, POSITIVE, POSITIVE, FINITE, FINITE), True),
    "model.hand_wrench": (model.hand_wrench, (ANY,) * 2 + (FINITE,) + (ANY,) * 7 + (POSITIVE,) + (FINITE,) * 3
                          + (ANY,) * 2, True),
    "model.leading": (model.leading, (ANY, POSITIVE, GOAL, GOAL, ANY, ANY, FLAG, FLAG, ANY, ANY, POSITIVE, ANY,
                                      POSITIVE, ANY), True),
    "model.resisted_for": (model.resisted_for, (ANY, FLAG, POSITIVE), True),
    "model.retime_due": (model.retime_due, (ANY, ANY, POSITIVE, FLAG, GOAL, GOAL, ANY), True),
    "perception.pick": (perception.pick, (GOAL, ANY, GOAL, FLAG, ANY), True),
    "perception.vote": (perception.vote, (ANY, FLAG, POSITIVE), True),
    "perception.quiet_for": (perception.quiet_for, (ANY, FLAG, POSITIVE), True),
    "perception.first_reached": (perception.first_reached, (GOAL, GOAL, ANY, POSITIVE), True),
    "perception.felt_partner": (perception.felt_partner, (ANY,) * 6 + (POSITIVE,), False),
    "perception.goal_cosine": (perception.goal_cosine, (ANY, ANY, POSITIVE, FINITE, FINITE, ANY, ANY), True),
    "interface.conflicting": (interface.conflicting, (FLAG, GOAL, GOAL), False),
    "interface.held_for": (interface.held_for, (FLAG, FLAG, ANY, POSITIVE), True),
    "interface.idle_for": (interface.idle_for, (FLAG, ANY, POSITIVE), True),
    "interface.ramped": (interface.ramped, (ANY, ANY, POSITIVE, FINITE, FINITE), True),
    "interface.tally": (_tally, (TIES, TIES, TIES), True),
    "interface.drop_due": (interface.drop_due, (ANY, ANY, ANY), False),
    "loop.stretch": (loop.stretch, (ANY,) * 8, False),
    "loop.peak": (loop.peak, (ANY, ANY, FLAG), True),
    "loop.active": (loop.active, (ANY, ANY, POSITIVE), False),
    "loop.ended_by": (loop.ended_by, (FLAG, FLAG, GOAL, FLAG), True),
    "loop.grasps": (loop.grasps, (ANY, POSITIVE), False),
    "interface.along": (interface.along, (ANY,) * 4, False),
    "restart.standoff": (restart.standoff, (ANY, FLAG, ANY, ANY), True),
}


def _as_tuple(value):
    return value if isinstance(value, tuple) else (value,)


def _same(a, b) -> bool:
    """The same float bit for bit, or both NaN (or the same bool or int)."""
    a, b = float(a), float(b)
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)


@pytest.mark.parametrize("name", LAWS)
@settings(max_examples=max(200, settings.default.max_examples))  # cheap: more examples than the suite's default
@given(data=st.data())
def test_the_float_and_array_paths_agree(name, data):
    law, inputs, takes_ops = LAWS[name]
    n = data.draw(st.integers(1, 8), label="trials")
    columns = [data.draw(st.lists(s, min_size=n, max_size=n), label=f"argument {i}") for i, s in enumerate(inputs)]
    extra = (FLOATS,) if takes_ops else ()
    on_floats = getattr(law, "floats", law)  # the float form the scalar drivers call
    try:
        alone = [_as_tuple(on_floats(*(c[i] for c in columns), *extra)) for i in range(n)]
    except ZeroDivisionError:  # a divisor no driver passes on floats (they test it first)
        assume(False)
    arrays = [np.array(c, dtype=bool if isinstance(c[0], bool) else float) for c in columns]
    with np.errstate(all="ignore"):
        together = _as_tuple(law(*arrays, *((ARRAYS,) if takes_ops else ())))
    for j, out in enumerate(together):
        out = np.broadcast_to(np.asarray(out), (n,))
        for i in range(n):
            assert _same(alone[i][j], out[i]), (
                f"{name} differs: output {j} of trial {i} is {alone[i][j]!r} on floats, {out[i]!r} on arrays "
                f"(inputs {[c[i] for c in columns]})")


@settings(max_examples=max(100, settings.default.max_examples))
@given(weights=st.lists(FINITE, min_size=3 * 13, max_size=3 * 13), intercepts=st.lists(FINITE, min_size=3, max_size=3),
       sample=st.lists(ANY, min_size=10, max_size=10))
def test_the_generated_scorer_is_the_kernels_score_of_its_goal_features(weights, intercepts, sample):
    """One trial's scores come from code generated from the model; they are `score` of
    `goal_features` (the engine's path), bit for bit."""
    from proactive_hri.plant.goals import GoalLayout
    from proactive_hri.runtime.intent.model import IntentModel
    from proactive_hri.runtime.intent.recognizer import LdaRecognizer

    positions = GoalLayout().positions
    coef = tuple(tuple(weights[13 * g:13 * (g + 1)]) for g in range(3))
    model = IntentModel(coef=coef, intercept=tuple(intercepts), classes=(0, 1, 2), goal_positions=positions,
                        idle_force=1.0)
    rec = LdaRecognizer(model, positions, 1.0)
    fx, fy, ft, x, y, yaw, vx, vy, wz, s0 = sample
    generated = rec._scores((fx, fy, ft), (x, y, yaw), (vx, vy, wz), (s0, fy, ft))
    per_goal = [goal_features.floats(fx, fy, vx, vy, x, y, gx, gy, FLOATS) for gx, gy in positions]
    x_vector = [f for f, _, _ in per_goal] + [v for _, v, _ in per_goal] + [p for _, _, p in per_goal] + [s0, fy, ft, wz]
    kernel = [recognizer.score(b, w, x_vector) for w, b in zip(coef, intercepts)]
    assert all(_same(a, b) for a, b in zip(generated, kernel)), f"recognizer scores differ: {generated} vs {kernel}"
