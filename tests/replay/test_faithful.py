"""Replay is faithful: a trial recorded by `proactive run --record` and replayed through its own chart
and parameters decides as it did, period by period -- every shipped pairing."""

import json
import math

import numpy as np
import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

from proactive_hri.runtime.paths import behaviours_dir, specs_dir
from proactive_hri.runtime.recording import read_recording
from proactive_hri.runtime.replay import read, run_replay
from proactive_hri.runtime.replay.rebuild import parse_overrides

PAIRINGS = sorted(p.name for p in (specs_dir() / "trials").glob("*_vs_*.yaml"))


def test_every_pairing_is_here():
    assert len(PAIRINGS) == 13


@pytest.mark.parametrize("pairing", PAIRINGS)  # the whole sweep: about 30 s of wall time on 2 busy cores
def test_the_recorded_chart_decides_as_recorded_period_by_period(pairing, cli, tmp_path):
    code, out, err = cli("run", specs_dir() / "trials" / pairing, "--record", "trial.mcap", "--json")
    assert code == 0, err
    ran = json.loads(out)
    code, out, err = cli("replay", "trial.mcap", "--json")
    assert code == 0, err
    replayed = json.loads(out)
    found = replayed.pop("replay")
    assert found["faithful"] and found["divergence"] is None
    assert replayed["transitions"] == ran["transitions"]  # the same transitions at the same periods
    assert replayed == ran  # and every field `run --json` gives
    assert set(found["first_difference"]) == {"Fref", "Fact", "Fstr", "intent"}
    assert all(v is None for v in found["first_difference"].values())  # F_ref, F_act, F_str, intent: bit for bit
    # the state of every period, against the recording's own /hlc/state
    replay = run_replay(read(tmp_path / "trial.mcap"))
    assert replay.states == read_recording(tmp_path / "trial.mcap").table()["state"]


def test_the_text_says_it_is_faithful(cli):
    cli("run", specs_dir() / "trials" / "soft_vs_soft_diff.yaml", "--record", "t.mcap")
    code, out, _ = cli("replay", "t.mcap")
    assert code == 0
    assert "faithful: the 4 recorded transitions again, at the same periods" in out
    assert "counterfactual" not in out


@pytest.fixture(scope="module")
def hard_abort(tmp_path_factory):
    """A hard-vs-hard trial whose stretch rises well above F_max while negotiating (it aborts at F_abort)."""
    from proactive_hri.runtime.cli.main import main

    path = tmp_path_factory.mktemp("abort") / "hard.mcap"
    assert main(["run", str(specs_dir() / "trials" / "hard_vs_hard_diff.yaml"), "--record", str(path)]) == 0
    return path


def _first_crossing(path, f_abort: float) -> int | None:
    """The first HLC tick at which the recorded stretch is above `f_abort` while the chart is negotiating
    (hard's abort transition is on `negotiate`), from the recording alone."""
    table = read_recording(path).table()
    stretch = np.hypot(table["Fstr_x_N"], table["Fstr_y_N"])
    states = table["state"]
    for k in range(1, len(stretch)):
        if k % 10 == 0 and str(states[k - 1]).startswith("negotiate") and stretch[k] > f_abort:
            return k
    return None


@settings(max_examples=8)
@given(fraction=st.floats(0.05, 0.95))
def test_F_abort_below_the_recorded_peak_diverges_where_the_stretch_first_crossed_it(hard_abort, fraction):
    recorded = read(hard_abort)
    parameters = json.loads(recorded.config["parameters"])
    top = min(recorded.summary["peak_stretch_N"], parameters["F_abort"])  # lowered: below the peak and the recorded F_abort
    f_abort = round(parameters["F_max"] + fraction * (top - parameters["F_max"]), 3)  # above F_max (a constraint)
    expected = _first_crossing(hard_abort, f_abort)
    assert expected is not None  # the recorded abort itself crossed it, if nothing earlier did
    replay = run_replay(recorded, overrides=parse_overrides([f"F_abort={f_abort}"]))
    aborted = next(round(t * 500) for t, _, target in recorded.transitions if target == "abort")
    if expected == aborted:  # first crossed where the recorded trial aborted anyway: the same decision
        assert replay.divergence is None and replay.faithful
        return
    assert replay.divergence is not None
    assert replay.divergence.period == expected
    assert replay.divergence.replayed_state == "abort"
    assert math.isclose(replay.divergence.inputs["stretch_N"], float(np.round(np.hypot(
        *read_recording(hard_abort).table()["Fstr_x_N"][expected:expected + 1],
        *read_recording(hard_abort).table()["Fstr_y_N"][expected:expected + 1]), 4)), abs_tol=1e-4)
    # everything after it is counterfactual, and says so
    summary = replay.summary()
    assert summary["replay"]["counterfactual_from_s"] == summary["replay"]["divergence"]["t_s"]
    assert "counterfactual" in summary["replay"]["limit"]


def test_a_chart_edited_since_the_trial_replays_as_it_ran(cli, tmp_path):
    """The recording holds every chart file's text: the chart as it ran, not as the file says now."""
    chart = (behaviours_dir() / "hard.yaml").read_text()
    assert "when: stretch > F_abort," in chart
    (tmp_path / "my_hard.yaml").write_text(chart.replace("statechart: hard", "statechart: my_hard"))
    trial = (specs_dir() / "trials" / "hard_vs_soft_diff.yaml").read_text()
    (tmp_path / "trial.yaml").write_text(trial.replace("behaviour: hard", "behaviour: my_hard"))
    assert cli("run", "trial.yaml", "--record", "t.mcap")[0] == 0
    # the person's own edit after the trial: a robot that aborts at half the stretch
    (tmp_path / "my_hard.yaml").write_text(chart.replace("statechart: hard", "statechart: my_hard")
                                           .replace("when: stretch > F_abort,", "when: stretch > F_abort / 2,"))
    code, out, err = cli("replay", "t.mcap", "--json")
    assert code == 0, err
    assert json.loads(out)["replay"]["faithful"]
    code, out, err = cli("replay", "t.mcap", "--behaviour", "my_hard.yaml", "--json")
    assert code == 0, err
    edited = json.loads(out)
    assert edited["behaviour"] == "my_hard" and edited["replay"]["divergence"]["replayed_state"] == "abort"


@settings(max_examples=6, phases=[Phase.explicit, Phase.reuse, Phase.generate])  # a failure is shown as found
@given(seed=st.integers(0, 2**32), subject=st.integers(0, 9), pairing=st.sampled_from(
    ["soft_vs_soft_diff.yaml", "hard_vs_hard_diff.yaml", "follower_vs_soft.yaml"]))
def test_any_seed_and_subject_replays_as_it_ran(tmp_path_factory, seed, subject, pairing):
    from proactive_hri.runtime.config import load_trial_config
    from proactive_hri.runtime.recording.metadata import trial_record
    from proactive_hri.runtime.trial import run_trial

    config = load_trial_config(specs_dir() / "trials" / pairing, {"seed": seed})  # as `run --seed` gives it
    config.partner["subject"] = subject
    config.overrides["F_C"] = 20.0  # an override a caller added: in the config record, not in the file's text
    result = run_trial(config)
    path = tmp_path_factory.mktemp("any") / "t.mcap"
    result.recorder.write(path, *trial_record(result))
    replay = run_replay(read(path))
    assert replay.faithful and all(k is None for k in replay.signals.values()) and not replay.notes
    assert replay.result.summary() == result.summary()
