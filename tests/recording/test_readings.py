"""The rows hold every recogniser reading, though the loop computes only those an HLC tick reads:
the rest are filled in from the rows once its periods are over, bit for bit what it would have computed."""

import pytest

from proactive_hri.plant.protocol import Pose
from proactive_hri.runtime.config import load_trial_config
from proactive_hri.runtime.control.recorder import COLUMNS, Recorder
from proactive_hri.runtime.paths import specs_dir
from proactive_hri.runtime.trial import build, run_trial

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("name", ["soft_vs_soft_diff.yaml", "hard_vs_hard_diff.yaml"])
def test_every_reading_is_in_the_rows(name):
    config = load_trial_config(specs_dir() / "trials" / name)
    spec, layout, robot_goal, plant, loop = build(config)
    loop.recorder = Recorder()
    plant.reset(Pose())
    loop.run(config.duration)
    plant.close()
    recognizer, every = loop.recognizer, loop.rates.intent_every
    rows, extras = loop.recorder.rows, loop.recorder.extras
    x, fh, fstr, i_col = (COLUMNS.index(n) for n in ("x", "FH_x", "Fstr_x", "intent"))
    held = None
    for k, (row, extra) in enumerate(zip(rows, extras)):
        if k % every == 0:  # a reading: what the recogniser makes of the row's own inputs
            intent = recognizer(row[fh:fh + 3], row[x:x + 3], row[x + 3:x + 6], row[fstr:fstr + 3])
            held = (-1 if intent is None else intent, list(recognizer.last_scores))
        assert (row[i_col], list(extra[2])) == held, f"period {k}"  # held until the next reading


def test_recording_changes_nothing_the_trial_does():
    config = specs_dir() / "trials" / "soft_vs_soft_diff.yaml"
    assert run_trial(config, record=True).summary() == run_trial(config, record=False).summary()
