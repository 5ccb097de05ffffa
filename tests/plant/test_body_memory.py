"""The tray's body state read and written in place moves the numbers Chipmunk's API moves."""

import pymunk

from proactive_hri.plant import body_memory as bm
from proactive_hri.runtime.paths import specs_dir
from proactive_hri.runtime.trial import run_trial


def test_the_installed_chipmunk_is_read_in_place():
    assert bm.layout_matches()  # else every tray silently takes the slower path
    assert isinstance(bm.body_memory(pymunk.Body(1.0, 1.0)), memoryview)


def test_in_place_and_through_the_api_agree():
    body = pymunk.Body(2.0, 3.0)
    body.position, body.angle, body.velocity, body.angular_velocity = (1.0, 2.0), 0.5, (0.25, -0.5), 0.125
    fast, slow = bm._in_place(body), bm._ThroughApi(body)
    fields = (bm.MASS, bm.MOMENT, bm.P_X, bm.P_Y, bm.V_X, bm.V_Y, bm.F_X, bm.F_Y, bm.ANGLE, bm.W, bm.TORQUE)
    assert [fast[i] for i in fields] == [slow[i] for i in fields]
    for value, i in enumerate((bm.V_X, bm.V_Y, bm.W, bm.F_X, bm.F_Y, bm.TORQUE), start=1):
        slow[i] = float(value)
        assert fast[i] == float(value)
    assert tuple(body.velocity) == (1.0, 2.0) and body.angular_velocity == 3.0
    assert tuple(body.force) == (4.0, 5.0) and body.torque == 6.0


def test_a_trial_through_the_api_is_bit_identical(monkeypatch):
    path = specs_dir() / "trials" / "soft_vs_soft_diff.yaml"
    fast = run_trial(path)
    monkeypatch.setattr(bm, "layout_matches", lambda: False)
    slow = run_trial(path)
    assert repr(slow.recorder.rows) == repr(fast.recorder.rows)
    assert repr(slow.end) == repr(fast.end) and slow.partner_events == fast.partner_events
