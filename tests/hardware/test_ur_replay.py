"""A trial on the (emulated) robot replays as it ran: the UR twin's recording -- its wrenches from the
UDP sensor stream at the robot's clock, its pose from RTDE -- fed back through the trial's chart
decides as recorded, period by period. Loopback only, on an address of its own."""

import os
from pathlib import Path

import pytest

from .conftest import EMULATOR_CONFIG, FREEZE_TOLERANT, start_twin

HOST = os.environ.get("PROACTIVE_UR_REPLAY_HOST", "127.0.0.44")  # apart from the other modules' emulators

pytestmark = [pytest.mark.hardware, pytest.mark.slow]


@pytest.fixture(scope="module")
def twin():
    yield from start_twin(HOST)


def test_a_twin_trial_replays_as_it_ran(twin, tmp_path):
    from proactive_hri.runtime.config import load_trial_config
    from proactive_hri.runtime.recording.metadata import trial_record
    from proactive_hri.runtime.replay import read, run_replay
    from proactive_hri.runtime.trial import run_trial

    config = load_trial_config(EMULATOR_CONFIG.parents[1] / "trials" / "ur10e_kcg.yaml")  # KCG toward g2
    twin.control.request("participant", commitment="soft", goal="g2", subject=1, seed=3)
    config.plant = {"kind": "ur", "hardware": str(EMULATOR_CONFIG), "host": HOST,
                    "overrides": {"sensor_stream.port": twin.sensor_port, "sensor_stream.source.host": HOST,
                                  **FREEZE_TOLERANT}}
    config.partner = None  # on the robot the partner is whoever holds the handle: the twin's participant
    config.overrides["sensor_timeout"] = FREEZE_TOLERANT["sensor_stream.stale_after"]
    result = run_trial(config)
    path = Path(tmp_path) / "ur.mcap"
    result.recorder.write(path, *trial_record(result))
    recorded = read(path)
    assert float(recorded.config["sensor_rate_hz"]) == 200.0  # the UDP stream's rate, as the adapter filtered it
    replay = run_replay(recorded)
    assert replay.faithful, replay.summary()["replay"]
    assert replay.result.summary()["transitions"] == result.summary()["transitions"]
    # The signals themselves (F_ref, F_act, F_str, the intent) replay bit for bit in simulated trials
    # (test_faithful); on the twin, now and then (1 run in several under load) the stretch first differs at
    # some period while every decision still matches: a gap in what the UR recording holds of the readings
    # the loop filtered, not yet found. Until it is, this test holds the decisions, which replay promises.
