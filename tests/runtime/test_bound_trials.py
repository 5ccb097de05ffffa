"""A trial whose drawn numbers are bound to a chart compiled for other numbers runs as the trial
compiled for its own: the same outcome, transitions and every recorded period, bit for bit."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from proactive_hri.runtime import trial as trials
from proactive_hri.runtime.config import load_trial_config

HARD = Path(__file__).resolve().parents[2] / "specs" / "trials" / "hard_vs_hard_diff.yaml"


def _run(tmp_path: Path, name: str, overrides: str):
    path = tmp_path / f"{name}.yaml"
    text = HARD.read_text().replace("behaviour: hard", f"behaviour: {HARD.parents[2] / 'behaviours' / 'hard.yaml'}")
    path.write_text(text.replace("limits: {duration: 30.0}", f"limits: {{duration: 6.0}}\noverrides: {overrides}"))
    return trials.run_trial(load_trial_config(path))


def test_a_bound_trial_is_the_trial_compiled_for_its_numbers(tmp_path):
    trials._COMPILED.clear(), trials._BINDS.clear()
    _run(tmp_path, "template", "{F_abort: 33.5, agree_hold: 0.7}")  # compiles hard for these numbers
    bound = _run(tmp_path, "bound", "{F_abort: 24.25, agree_hold: 0.45}")
    assert len(trials._COMPILED) == 1  # the second trial compiled nothing
    trials._COMPILED.clear(), trials._BINDS.clear()
    fresh = _run(tmp_path, "bound", "{F_abort: 24.25, agree_hold: 0.45}")
    assert bound.parameters == fresh.parameters and bound.parameters["F_abort"] == 24.25
    assert bound.summary() == fresh.summary()
    assert np.array_equal(bound.recorder.data, fresh.recorder.data, equal_nan=True)
