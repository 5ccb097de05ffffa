"""A whole trial through the real runtime, the real ur_rtde client and the emulator: the KCG
behaviour on `specs/trials/ur10e_kcg.yaml`, the person at the handle played by a constant push
on the emulator's human-side sensor after the grasp-now beep."""

from __future__ import annotations

import threading

import pytest

pytestmark = pytest.mark.hardware


# Faults that only say the client or the emulator went silent for a moment: on a shared 2-core machine
# either process can be descheduled for > 100 ms, which a controller on its own hardware never is. One
# such fault gets one more trial; any other fault, or a second one, fails the test.
SILENCE = ("script_stopped", "stale_timestamp", "stale_sensor", "command")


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
    # A whole trial through the runtime is the point here, not the watchdog's 20 ms (test_ur_emulator
    # and test_ur_faults time that).
    config.plant = {"kind": "ur", "hardware": str(emu.config_path), "host": emu.host,
                    "overrides": {"sensor_stream.port": emu.sensor_port, "watchdog.min_frequency": 10.0}}
    config.duration = 10.0

    def person():
        reset_done.wait(20)
        emu.control.request("set_sensor", sensor=1, wrench=[6.0, 0, 0, 0, 0, 0])  # pushes toward g2

    for attempt in (1, 2):
        emu.control.request("set_sensor", sensor=1, wrench=[0.0] * 6)  # no hand on the tray before the reset
        reset_done.clear()
        threading.Thread(target=person, daemon=True).start()
        try:
            result = run_trial(config)
            break
        except UrFault as fault:  # say what the emulated controller saw
            if attempt == 2 or fault.kind not in SILENCE:
                pytest.fail(f"{fault}; emulator log: {emu.control.state()['log'][-8:]}")
    summary = result.summary()
    assert summary["outcome"] == "nominal" and summary["goal_reached"] == "g2", summary
    state = emu.control.state()
    assert not state["program_running"] and max(map(abs, state["speed"])) < 0.05
