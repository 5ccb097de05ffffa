"""A whole trial through the real runtime, the real ur_rtde client and the emulator: the KCG
behaviour on `specs/trials/ur10e_kcg.yaml`, the person at the handle played by a constant push
on the emulator's human-side sensor after the grasp-now beep."""

from __future__ import annotations

import pytest

pytestmark = pytest.mark.hardware


def test_kcg_trial_on_the_emulated_ur10e(emu, kcg_with_a_person):
    result = kcg_with_a_person.run()
    summary = result.summary()
    assert summary["outcome"] == "nominal" and summary["goal_reached"] == "g2", summary
    state = emu.control.state()
    assert not state["program_running"] and max(map(abs, state["speed"])) < 0.05
