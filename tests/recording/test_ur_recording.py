"""A trial on the (emulated) robot is recorded like a simulated one: every period, every channel.

The UR loopback emulator on a loopback address of its own (127.0.0.63: the hardware tests use
127.0.0.42 to 127.0.0.50), a person's 6 N push toward g2 set on its human-side sensor once the adapter has reset."""

import faulthandler
import importlib.util
import json
import socket
import threading
import time

import numpy as np
import pytest

from proactive_hri.runtime.paths import specs_dir

HOST = "127.0.0.63"
DEADLINE = 60.0  # s: a call stuck inside ur_rtde holds the GIL, so only faulthandler can end the test
FREEZE_TOLERANT = {"watchdog.min_frequency": 4.0, "checks.stale_cycles": 150, "sensor_stream.stale_after": 0.3}

pytestmark = [pytest.mark.hardware, pytest.mark.slow]


@pytest.fixture
def emulator():
    if importlib.util.find_spec("rtde_control") is None:
        pytest.skip("ur_rtde is not installed (pip install 'proactive[hardware]')")
    from proactive_hri.plant.ur.emulator import EmulatorOptions, EmulatorProcess, ports_free

    problem = ports_free(HOST)
    if problem:
        pytest.skip(f"UR emulator ports unavailable: {problem}")
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    sensor_port = s.getsockname()[1]
    s.close()
    faulthandler.dump_traceback_later(DEADLINE, exit=True)
    em = EmulatorProcess(EmulatorOptions(host=HOST, sensor_target=("127.0.0.1", sensor_port))).start()
    em.sensor_port = sensor_port
    time.sleep(0.5)
    if em.process.poll() is not None:  # it could not bind: whatever answered is not ours to drive
        em.stop()
        faulthandler.cancel_dump_traceback_later()
        pytest.skip(f"the UR emulator could not bind its ports on {HOST}")
    try:
        yield em
    finally:
        em.stop()
        faulthandler.cancel_dump_traceback_later()


def test_a_trial_on_the_emulated_robot_records_every_period(emulator, monkeypatch, tmp_path):
    from proactive_hri.plant.ur import UrFault, UrPlant
    from proactive_hri.runtime.config import load_trial_config
    from proactive_hri.runtime.recording import PERIODIC, read_recording
    from proactive_hri.runtime.recording.metadata import trial_record
    from proactive_hri.runtime.trial import run_trial

    reset_done = threading.Event()
    real_reset = UrPlant.reset

    def reset(self, start):
        sample = real_reset(self, start)
        reset_done.set()
        return sample

    monkeypatch.setattr(UrPlant, "reset", reset)
    config = load_trial_config(specs_dir() / "trials" / "ur10e_kcg.yaml")
    config.plant = {"kind": "ur", "hardware": str(specs_dir() / "hardware" / "ur10e_emulator.yaml"), "host": HOST,
                    "overrides": {"sensor_stream.port": emulator.sensor_port, "sensor_stream.source.host": HOST,
                                  **FREEZE_TOLERANT}}
    config.overrides["sensor_timeout"] = FREEZE_TOLERANT["sensor_stream.stale_after"]
    config.duration = 10.0

    def person():
        reset_done.wait(20)
        emulator.control.request("set_sensor", sensor=1, wrench=[6.0, 0, 0, 0, 0, 0])

    emulator.control.request("set_sensor", sensor=1, wrench=[0.0] * 6)
    threading.Thread(target=person, daemon=True).start()
    try:
        result = run_trial(config)
    except UrFault as fault:
        pytest.fail(f"{fault}; emulator log: {emulator.control.state()['log'][-8:]}")
    path = tmp_path / "ur.mcap"
    result.recorder.write(path, *trial_record(result))
    recording = read_recording(path)
    periods = len(result.recorder)
    assert periods > 500 and all(recording.counts[c.topic] == periods for c in PERIODIC)
    assert recording.log_times["/wrench/human/raw"].tolist() == [k * 2_000_000 for k in range(periods)]
    table = recording.table()
    assert np.max(table["FHraw_x_N"]) > 5.0  # the person's push, as the adapter read it
    assert json.loads(recording.metadata["config"]["plant"])["kind"] == "ur"
    assert json.loads(recording.metadata["outcome"]["summary"])["goal_reached"] == result.summary()["goal_reached"]
