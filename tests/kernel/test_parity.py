"""Every law of the kernel gives the same bits on one trial's floats and on arrays over trials.

Each law is drawn random inputs, NaN and infinities included where its drivers may meet them; it
is run once per element on floats (`FLOATS`) and once on the arrays (`ARRAYS`), and every element
of every output must be the same float, bit for bit (NaN matches NaN). A failure names the law.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from proactive_hri.plant import goals
from proactive_hri.plant.kernel import ARRAYS, FLOATS
from proactive_hri.runtime.control import action_force, admittance, filters, safety
from proactive_hri.runtime.intent import recognizer
from proactive_hri.runtime.intent.features import goal_features

EDGES = st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, 1e-9, -1e-9, 1e-300, 5e-324, 1.0, -1.0])
ANY = EDGES | st.floats(allow_nan=True, allow_infinity=True)  # the edges often: laws branch on them
FINITE = st.floats(-1e6, 1e6)
POSITIVE = st.floats(1e-6, 1e6)
SMALL = st.floats(-2.0, 2.0)
FLAG = st.booleans()


def _cascade(x, z0, z1, b0, b1, b2, a1, a2, ops):
    """filters.cascade over one section, its state returned beside its output."""
    state = [[z0, z1]] if ops is FLOATS else np.array([[z0, z1]])
    out = filters.cascade(x, state, [(b0, b1, b2, a1, a2)] if ops is FLOATS else np.array([[b0, b1, b2, a1, a2]]))
    return out, state[0][0], state[0][1]


def _finite_sample(px, py, pyaw, vx, vy, wz, r0, r1, r2, h0, h1, h2, new_reading, ops):
    return safety.finite_sample((px, py, pyaw), (vx, vy, wz), (r0, r1, r2), (h0, h1, h2), new_reading, ops)


def _score(b, w0, w1, w2, x0, x1, x2, ops):
    if ops is FLOATS:
        return recognizer.score(b, (w0, w1, w2), (x0, x1, x2))
    return recognizer.score(b, np.array([w0, w1, w2]), [x0, x1, x2])


# (law, its inputs, whether it takes `ops`)
LAWS = {
    "admittance.admit": (admittance.admit, (ANY, ANY, POSITIVE, POSITIVE, POSITIVE, POSITIVE, POSITIVE), True),
    "admittance.toward": (admittance.toward, (ANY, ANY, POSITIVE, POSITIVE), True),
    "action_force.approach": (action_force.approach, (ANY, ANY, POSITIVE), False),
    "filters.cascade": (_cascade, (ANY, FINITE, FINITE, SMALL, SMALL, SMALL, SMALL, SMALL), True),
    "safety.finite_sample": (_finite_sample, (ANY,) * 12 + (FLAG,), True),
    "safety.stale": (safety.stale, (ANY, ANY, POSITIVE), False),
    "safety.ramp": (safety.ramp, (ANY, ANY, POSITIVE), True),
    "safety.at_rest": (safety.at_rest, (ANY, ANY, POSITIVE), False),
    "goals.on_site": (goals.on_site, (ANY, ANY, FINITE, FINITE, POSITIVE), False),
    "goals.direction": (goals.direction, (FINITE, FINITE, ANY, ANY), True),
    "features.goal_features": (goal_features, (ANY, ANY, ANY, ANY, ANY, ANY, FINITE, FINITE), True),
    "recognizer.score": (_score, (FINITE,) * 4 + (ANY,) * 3, True),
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
    try:
        alone = [_as_tuple(law(*(c[i] for c in columns), *extra)) for i in range(n)]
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
