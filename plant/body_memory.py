"""A Chipmunk body's state, read and written in place.

The tray's 500 Hz step reads the tray's pose and twist and writes its force, torque and the
grip's twist: through pymunk's cffi bindings that is eight calls, each building or parsing a
struct (about 1 us a step, a tenth of the step). Chipmunk keeps these fields of a `cpBody` as
consecutive doubles, so a memoryview of the struct reads and writes them as plain Python floats
at a third of the cost, with the same values the getters and setters move (the setters' only
other work, waking a sleeping body, does nothing in a space that never sleeps, as the tray's).

The layout is Chipmunk's, not a public API: `body_memory` checks it once per process against the
getters and setters on a probe body and, if it differs, gives a view that calls them instead
(slower, the same numbers).

A joint's only state that outlives a step is its accumulated impulse (`jAcc`, the next step's warm
start); Chipmunk has no setter for it. `clear_impulses` zeroes it in place, so a tray's joints can
serve another trial as new ones would (plant/trays.py reuses them: fresh joints, allocated as trials
come and go, end up scattered in memory, and Chipmunk's step slows with it). Its layout is checked
once per process too; where it differs, `joints_layout_matches()` is False and joints are not reused.
"""

from __future__ import annotations

import functools
import math

import pymunk
from pymunk._chipmunk import ffi, lib

# Indices of the doubles of a `cpBody` (after its two integration function pointers: m, m_inv,
# i, i_inv, cog, then these), as Chipmunk's chipmunk_structs.h lays them out.
MASS, MOMENT = 2, 4
P_X, P_Y, V_X, V_Y, F_X, F_Y, ANGLE, W, TORQUE = 8, 9, 10, 11, 12, 13, 14, 15, 16
_SIZE = TORQUE + 1  # doubles viewed

# Indices of the doubles of a `cpConstraint` (after six pointers: class, space, a, b, next_a, next_b)
# and of the joints that extend it (after the constraint's 13 words), as chipmunk_structs.h lays them out.
MAX_FORCE, ERROR_BIAS, MAX_BIAS = 6, 7, 8
PIVOT_ANCHORS, PIVOT_IMPULSE = (13, 14, 15, 16), (25, 26)  # anchorA, anchorB; jAcc
GEAR_PHASE, GEAR_RATIO, GEAR_RATIO_INV, GEAR_IMPULSE = 13, 14, 15, 18


def _in_place(body) -> memoryview:
    """The first `_SIZE` doubles of a pymunk body's `cpBody`."""
    return memoryview(ffi.buffer(ffi.cast("char *", body._body), _SIZE * 8)).cast("d")


@functools.cache
def layout_matches() -> bool:
    """Whether this process's Chipmunk lays a body out as the indices above say (checked both ways
    on a probe body: every value the getters see at its index, every index written read back)."""
    probe = pymunk.Body(1.25, 2.5)
    probe.position = (0.5, -0.75)
    probe.angle = 0.875
    h = probe._body
    lib.cpBodySetVelocity(h, (1.5, -2.25))
    lib.cpBodySetAngularVelocity(h, 0.375)
    lib.cpBodySetForce(h, (3.5, -4.75))
    lib.cpBodySetTorque(h, 5.125)
    view = _in_place(probe)
    seen = (view[MASS], view[MOMENT], view[P_X], view[P_Y], view[V_X], view[V_Y], view[F_X], view[F_Y],
            view[ANGLE], view[W], view[TORQUE])
    if seen != (1.25, 2.5, 0.5, -0.75, 1.5, -2.25, 3.5, -4.75, 0.875, 0.375, 5.125):
        return False
    view[V_X], view[V_Y], view[W], view[F_X], view[F_Y], view[TORQUE] = -1.0, 2.0, -3.0, 4.0, -5.0, 6.0
    v, f = lib.cpBodyGetVelocity(h), lib.cpBodyGetForce(h)
    return (v.x, v.y, lib.cpBodyGetAngularVelocity(h), f.x, f.y, lib.cpBodyGetTorque(h)) == (-1.0, 2.0, -3.0, 4.0, -5.0, 6.0)


def _joint_in_place(joint) -> memoryview:
    """The doubles of a pivot or gear joint's struct, up to its impulse (within the struct of each)."""
    last = PIVOT_IMPULSE[1] if isinstance(joint, pymunk.PivotJoint) else GEAR_IMPULSE
    return memoryview(ffi.buffer(ffi.cast("char *", joint._constraint), (last + 1) * 8)).cast("d")


@functools.cache
def joints_layout_matches() -> bool:
    """Whether this process's Chipmunk lays a pivot and a gear joint out as the indices above say:
    the settable fields seen where they are set, and after a step that pushes both joints, their
    impulses (the getters' |jAcc|) where the indices say, and zero once cleared there."""
    space = pymunk.Space()
    body, grip = pymunk.Body(2.0, 0.5), pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    body.position, grip.position = (0.25, -0.5), (0.75, -0.5)
    pivot, gear = pymunk.PivotJoint(grip, body, (0.75, -0.5)), pymunk.GearJoint(grip, body, 0.125, 2.0)
    for joint, (force, bias, most) in ((pivot, (1e6, 0.25, 3e5)), (gear, (2e6, 0.375, 4e5))):
        joint.max_force, joint.error_bias, joint.max_bias = force, bias, most
        view = _joint_in_place(joint)
        if (view[MAX_FORCE], view[ERROR_BIAS], view[MAX_BIAS]) != (force, bias, most):
            return False
    pivot_view, gear_view = _joint_in_place(pivot), _joint_in_place(gear)
    if tuple(pivot_view[i] for i in PIVOT_ANCHORS) != (*pivot.anchor_a, *pivot.anchor_b):
        return False
    if (gear_view[GEAR_PHASE], gear_view[GEAR_RATIO], gear_view[GEAR_RATIO_INV]) != (0.125, 2.0, 1.0 / 2.0):
        return False
    space.add(body, grip, pivot, gear)
    grip.velocity, grip.angular_velocity = (1.5, -0.75), 2.5
    space.step(0.01)
    jx, jy = (pivot_view[i] for i in PIVOT_IMPULSE)
    if not (pivot.impulse > 0 and pivot.impulse == math.sqrt(jx * jx + jy * jy)):
        return False
    if not (gear.impulse > 0 and gear.impulse == abs(gear_view[GEAR_IMPULSE])):
        return False
    clear_impulses(pivot, gear)
    ok = pivot.impulse == 0.0 and gear.impulse == 0.0
    space.remove(pivot, gear, body, grip)
    return ok


def clear_impulses(pivot, gear) -> None:
    """Zero a pivot and a gear joint's accumulated impulses, as a new joint has them (only where
    `joints_layout_matches()`)."""
    pivot_view, gear_view = _joint_in_place(pivot), _joint_in_place(gear)
    pivot_view[PIVOT_IMPULSE[0]] = pivot_view[PIVOT_IMPULSE[1]] = 0.0
    gear_view[GEAR_IMPULSE] = 0.0


class _ThroughApi:
    """The same indices, through Chipmunk's getters and setters (when the layout differs)."""

    def __init__(self, body):
        self._h = body._body

    def __getitem__(self, i: int) -> float:
        h = self._h
        if i in (P_X, P_Y):
            p = lib.cpBodyGetPosition(h)
            return p.x if i == P_X else p.y
        if i in (V_X, V_Y):
            v = lib.cpBodyGetVelocity(h)
            return v.x if i == V_X else v.y
        if i in (F_X, F_Y):
            f = lib.cpBodyGetForce(h)
            return f.x if i == F_X else f.y
        getters = {MASS: lib.cpBodyGetMass, MOMENT: lib.cpBodyGetMoment, ANGLE: lib.cpBodyGetAngle,
                   W: lib.cpBodyGetAngularVelocity, TORQUE: lib.cpBodyGetTorque}
        return getters[i](h)

    def __setitem__(self, i: int, value: float) -> None:
        h = self._h
        if i in (V_X, V_Y):
            v = lib.cpBodyGetVelocity(h)
            lib.cpBodySetVelocity(h, (value, v.y) if i == V_X else (v.x, value))
        elif i in (F_X, F_Y):
            f = lib.cpBodyGetForce(h)
            lib.cpBodySetForce(h, (value, f.y) if i == F_X else (f.x, value))
        elif i == W:
            lib.cpBodySetAngularVelocity(h, value)
        elif i == TORQUE:
            lib.cpBodySetTorque(h, value)
        else:
            raise IndexError(f"body field {i} is read-only here")


def body_memory(body):
    """Index a pymunk body's state by the constants above (`view[P_X]`, `view[F_Y] = f`). The view
    does not keep the body alive: hold the body as long as the view."""
    return _in_place(body) if layout_matches() else _ThroughApi(body)
