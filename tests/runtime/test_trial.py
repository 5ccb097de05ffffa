"""Whole KCG trials from config over the pymunk plant."""

from proactive_hri.runtime.config import load_trial_config
from proactive_hri.runtime.paths import specs_dir
from proactive_hri.runtime.trial import run_trial

TRIALS = specs_dir() / "trials"


def test_kcg_trial_ends_in_nominal_termination_at_the_common_goal():
    result = run_trial(TRIALS / "kcg.yaml")
    assert result.outcome == "nominal"
    assert (result.outcome.class_, result.outcome.reason) == ("success", "the tray ended on the common goal")
    assert result.final_state == "nominal"
    assert result.goal_reached == result.robot_goal == "g2"
    assert 0.5 < result.duration_s < 30.0
    names = [name for _, name, _ in result.robot_events]
    assert names[:2] == ["grasp detected", "aim"] and names[-1] == "goal reached"


def test_kcg_trial_ends_in_forced_termination_when_the_partner_overpowers_toward_another_goal():
    result = run_trial(TRIALS / "kcg_forced.yaml")
    assert result.outcome == "forced" and result.outcome.class_ == "failure"
    assert result.goal_reached == "g3"  # where the scripted partner pushed
    assert result.robot_goal == "g2"


def test_action_force_is_zero_on_the_goal_site_and_bounded_by_F_max():
    result = run_trial(TRIALS / "kcg.yaml")
    rec = result.recorder
    import numpy as np

    f_act = np.hypot(rec.column("Fact_x"), rec.column("Fact_y"))
    assert f_act.max() <= result.parameters["F_max"] + 1e-9
    assert f_act[-1] == 0.0  # the last period is on g2


def test_same_config_and_seed_give_identical_results():
    a = run_trial(TRIALS / "kcg.yaml")
    b = run_trial(TRIALS / "kcg.yaml")
    assert a.summary() == b.summary()
    assert a.recorder.rows == b.recorder.rows


def test_the_seed_changes_the_force_draw():
    config = load_trial_config(TRIALS / "kcg.yaml")
    draws = set()
    for seed in range(4):
        config.seed = seed
        result = run_trial(config)
        draws.add(next(d for _, n, d in result.robot_events if n == "sample_force"))
    assert len(draws) > 1


def test_an_unrecorded_trial_ends_as_a_recorded_one():
    """Unrecorded, the loop computes only the recogniser readings an HLC tick reads: the same trial."""
    paths = sorted(p for p in TRIALS.glob("*_vs_*.yaml") if not p.name.startswith("ur10e"))
    for path in paths:
        recorded, bare = run_trial(path), run_trial(path, record=False)
        assert bare.recorder is None
        assert repr(bare.end) == repr(recorded.end), path.name
        assert (bare.summary(), bare.trace, bare.robot_events, bare.partner_events) == (
            recorded.summary(), recorded.trace, recorded.robot_events, recorded.partner_events), path.name
