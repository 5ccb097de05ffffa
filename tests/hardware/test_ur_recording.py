"""A trial on the (emulated) robot is recorded like a simulated one: every period, every channel."""

import json

import numpy as np
import pytest

pytestmark = pytest.mark.hardware


def test_a_trial_on_the_emulated_robot_records_every_period(kcg_with_a_person, tmp_path):
    from proactive_hri.runtime.recording import PERIODIC, read_recording
    from proactive_hri.runtime.recording.metadata import trial_record

    result = kcg_with_a_person.run()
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
