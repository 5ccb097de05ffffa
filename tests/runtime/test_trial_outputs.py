"""What a trial hands a user speaks the user's language: goals by name, one time base, the outcome judged."""

import csv
import pickle

import pytest

from proactive_hri.runtime.config import load_trial_config
from proactive_hri.runtime.outcome import Outcome, summary_fields
from proactive_hri.runtime.paths import specs_dir
from proactive_hri.runtime.trial import run_trial

SIM_TRIALS = sorted(p for p in (specs_dir() / "trials").glob("*.yaml")
                    if load_trial_config(p).plant.get("kind", "sim") == "sim")
GOAL = {None, *(f"g{i}" for i in range(1, 13))}


def test_some_shipped_trials_are_simulated():
    assert len(SIM_TRIALS) >= 10


@pytest.mark.parametrize("path", SIM_TRIALS, ids=[p.stem for p in SIM_TRIALS])
def test_every_time_in_a_trials_json_is_on_the_duration_s_clock(path):
    summary = run_trial(path, record=False).summary()
    times = [t for t, _, _ in summary["transitions"]]
    assert all(0.0 <= t <= summary["duration_s"] for t in times), (times, summary["duration_s"])
    assert all(t <= summary["duration_s"] for t, _, _ in summary["human_events"])
    assert summary["grasp_s"] >= 0.0


@pytest.mark.parametrize("path", SIM_TRIALS, ids=[p.stem for p in SIM_TRIALS])
def test_goals_are_names_and_the_outcome_is_judged(path):
    result = run_trial(path, record=False)
    summary = result.summary()
    for key in ("robot_goal", "goal_reached", "human_goal", "human_heading", "tray_goal"):
        assert summary[key] in GOAL, (key, summary[key])
    assert result.robot_goal == summary["robot_goal"] and result.goal_reached == summary["goal_reached"]
    assert isinstance(result.outcome, Outcome) and result.outcome == summary["outcome"]
    assert (result.outcome.class_, result.outcome.reason) == (summary["class"], summary["reason"])
    assert summary_fields(result)["class"] == result.outcome.class_


def test_the_outcome_survives_pickling():
    result = run_trial(specs_dir() / "trials" / "kcg_forced.yaml", record=False)
    copy = pickle.loads(pickle.dumps(result.outcome))
    assert (copy, copy.class_, copy.reason, copy.success) == ("forced", "failure", result.outcome.reason, False)


def test_the_recorded_intent_is_a_goal_name(tmp_path):
    result = run_trial(specs_dir() / "trials" / "soft_vs_soft_diff.yaml")
    result.recorder.write_csv(tmp_path / "t.csv")
    with (tmp_path / "t.csv").open() as f:
        intents = {row["intent"] for row in csv.DictReader(f)}
    assert "g3" in intents and "none" in intents and intents <= {"none", "g1", "g2", "g3"}


def test_the_lock_step_engine_keeps_the_same_time_base():
    from proactive_hri.runtime.trial import run_trials

    results = run_trials(SIM_TRIALS, record=False, narrowest=2)  # every simulated trial together, in lock-step
    for path, result in zip(SIM_TRIALS, results):
        assert not isinstance(result, BaseException), (path, result)
        summary = result.summary()
        assert all(0.0 <= t <= summary["duration_s"] for t, _, _ in summary["transitions"]), (path.stem, summary)
        assert result.outcome.class_ == summary["class"]
