"""A whole trial through the real runtime, the real ur_rtde client and the emulator: the KCG
behaviour on `specs/trials/ur10e_kcg.yaml`, the person at the handle played by a constant push
on the emulator's human-side sensor after the grasp-now beep."""

from __future__ import annotations

import threading

import pytest

from .conftest import FREEZE_TOLERANT

pytestmark = pytest.mark.hardware


def test_kcg_trial_on_the_emulated_ur10e(emu, monkeypatch):
    from proactive_hri.plant.ur import UrFault, UrPlant
    from proactive_hri.runtime.config import load_trial_config
    from proactive_hri.runtime.trial import run_trial

    # The person pushes once the plant has reset (its bias is taken then), however long that takes.
    reset_done = threading.Event()
    real_reset = UrPlant.reset

    def reset(self, start):
        sample = real_reset(self, start)
        reset_done.set()
        return sample

    monkeypatch.setattr(UrPlant, "reset", reset)

    config = load_trial_config(emu.config_path.parents[1] / "trials" / "ur10e_kcg.yaml")
    # A whole trial through the runtime is the point here, not the silence checks' 20 ms
    # (test_ur_emulator and test_ur_faults time those).
    config.plant = {"kind": "ur", "hardware": str(emu.config_path), "host": emu.host,
                    "overrides": {"sensor_stream.port": emu.sensor_port, "sensor_stream.source.host": emu.host,
                                  **FREEZE_TOLERANT}}
    config.overrides["sensor_timeout"] = FREEZE_TOLERANT["sensor_stream.stale_after"]  # the runtime's own age check
    config.duration = 10.0

    def person():
        reset_done.wait(20)
        emu.control.request("set_sensor", sensor=1, wrench=[6.0, 0, 0, 0, 0, 0])  # pushes toward g2

    emu.control.request("set_sensor", sensor=1, wrench=[0.0] * 6)  # no hand on the tray before the reset
    threading.Thread(target=person, daemon=True).start()
    try:
        result = run_trial(config)
    except UrFault as fault:  # say what the emulated controller saw
        pytest.fail(f"{fault}; emulator log: {emu.control.state()['log'][-8:]}")
    summary = result.summary()
    assert summary["outcome"] == "nominal" and summary["goal_reached"] == "g2", summary
    state = emu.control.state()
    assert not state["program_running"] and max(map(abs, state["speed"])) < 0.05
