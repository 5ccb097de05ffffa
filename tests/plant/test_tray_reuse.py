"""A finished tray's bodies and joints, reused for the next trial (`reuse_tray`), are the tray
`add_tray` makes: every field of both bodies and both joints the same bits, and the same bits
after stepping both under the same inputs, whatever the parts went through before (NaN and
infinite twists and forces included)."""

from __future__ import annotations

import math

import pymunk
from hypothesis import given, settings
from hypothesis import strategies as st
from pymunk._chipmunk import lib as _cp

from proactive_hri.plant import body_memory as bm
from proactive_hri.plant.protocol import Pose
from proactive_hri.plant.tray import TrayParams, add_tray, reuse_tray

DT = 0.002
LENGTHS = st.floats(0.2, 2.0)
TRAYS = st.builds(lambda length, width, mass, grip: TrayParams(length, width, mass, grip * length / 2, length / 4),
                  LENGTHS, st.floats(0.1, 1.0), st.floats(0.1, 30.0), st.floats(0.0, 1.0))
COORDS = st.sampled_from([0.0, -0.0, 1.5, -2.0]) | st.floats(-5, 5)
POSES = st.builds(Pose, COORDS, COORDS, st.sampled_from([0.0, -0.0, math.pi, -math.pi / 2]) | st.floats(-10, 10))
ODD = st.sampled_from([math.nan, math.inf, -math.inf, 1e300, -0.0])
VALUE = st.floats(-50, 50) | ODD
# per step: the grip's twist and the tray's force and torque
INPUTS = st.lists(st.tuples(*[st.floats(-2, 2)] * 3, *[st.floats(-40, 40)] * 3), min_size=1, max_size=30)
HISTORY = st.lists(st.tuples(*[VALUE] * 6), max_size=30)


def _step(space, parts, inputs) -> None:
    body, grip = parts[0], parts[1]
    for vx, vy, w, fx, fy, torque in inputs:
        grip.velocity, grip.angular_velocity = (vx, vy), w
        body.force, body.torque = (fx, fy), torque
        _cp.cpSpaceStep(space._space, DT)


def _state(parts) -> list:
    """Every double of both bodies and both joints that a step reads or keeps, as bits (NaN == NaN)."""
    body, grip, pivot, gear = parts
    values = [*bm._in_place(body), *bm._in_place(grip), *(bm._joint_in_place(j)[i] for j in (pivot, gear)
                                                          for i in (bm.MAX_FORCE, bm.ERROR_BIAS, bm.MAX_BIAS))]
    values += [*(bm._joint_in_place(pivot)[i] for i in (*bm.PIVOT_ANCHORS, *bm.PIVOT_IMPULSE))]
    values += [bm._joint_in_place(gear)[i] for i in (bm.GEAR_PHASE, bm.GEAR_RATIO, bm.GEAR_RATIO_INV, bm.GEAR_IMPULSE)]
    values += [*body.rotation_vector, *grip.rotation_vector, body.mass, body.moment]
    return [v.hex() if v == v else "nan" for v in values]


def test_the_installed_chipmunk_lets_joints_be_reused():
    assert bm.joints_layout_matches()  # else every finished tray leaves the space and new ones scatter


@settings(max_examples=80, deadline=None)
@given(before=TRAYS, after=TRAYS, first=POSES, start=POSES, history=HISTORY, inputs=INPUTS)
def test_a_reused_tray_is_a_new_one_bit_for_bit(before, after, first, start, history, inputs):
    used = pymunk.Space()
    used.step(1e-9)
    parts = add_tray(used, before, first)[2]
    _step(used, parts, history)  # what the parts went through in their last trial
    reuse_tray(parts, after, start)
    new = pymunk.Space()
    new.step(1e-9)
    fresh = add_tray(new, after, start)[2]
    assert _state(parts) == _state(fresh)
    _step(used, parts, inputs)
    _step(new, fresh, inputs)
    assert _state(parts) == _state(fresh)
    for space, p in ((used, parts), (new, fresh)):
        space.remove(*p)
