"""The 13 features: names, a hand-computed example, edge cases, and the recogniser agreeing with them."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from proactive_hri.plant.goals import GoalLayout
from proactive_hri.runtime.intent.features import FEATURE_VERSION, feature_names, feature_spec, features, n_features

GOALS = GoalLayout().positions


def test_thirteen_features_for_three_goals_in_the_documented_order():
    assert FEATURE_VERSION == 1
    assert n_features(3) == 13
    assert feature_names(3) == [
        "force_g1", "force_g2", "force_g3", "velocity_g1", "velocity_g2", "velocity_g3",
        "power_g1", "power_g2", "power_g3", "stretch_x", "stretch_y", "stretch_tz", "yaw_rate",
    ]
    assert [u for _, u in feature_spec(3)] == ["N"] * 3 + ["m/s"] * 3 + ["W"] * 3 + ["N", "N", "N m", "rad/s"]


def test_a_sample_computed_by_hand():
    # tray centre at (0.1, 0), goal g2 straight ahead at (0.5, 0): u_2 = (1, 0)
    x = features((3.0, 1.0, 0.2), (0.1, 0.0, 0.05), (0.2, -0.1, 0.3), (4.0, -2.0, 0.5), GOALS)
    assert len(x) == 13
    assert x[1] == pytest.approx(3.0)  # F . u_2
    assert x[4] == pytest.approx(0.2)  # v . u_2
    assert x[7] == pytest.approx(0.6)  # f_2 v_2
    gx, gy = GOALS[0]
    d = math.hypot(gx - 0.1, gy)
    ux, uy = (gx - 0.1) / d, gy / d
    assert x[0] == pytest.approx(3.0 * ux + 1.0 * uy)
    assert x[3] == pytest.approx(0.2 * ux - 0.1 * uy)
    assert x[6] == pytest.approx(x[0] * x[3])
    assert x[9:] == [4.0, -2.0, 0.5, 0.3]


def test_on_a_goal_its_direction_is_zero_not_nan():
    x = features((3.0, 1.0, 0.0), (*GOALS[1], 0.0), (0.1, 0.0, 0.0), (0.0, 0.0, 0.0), GOALS)
    assert x[1] == 0.0 and x[4] == 0.0 and x[7] == 0.0
    assert all(math.isfinite(v) for v in x)


finite = st.floats(-100, 100, allow_nan=False)


@given(st.tuples(finite, finite, finite), st.tuples(finite, finite, finite), st.tuples(finite, finite, finite),
       st.tuples(finite, finite, finite))
def test_finite_inputs_give_finite_features(h, p, v, s):
    assert all(math.isfinite(value) for value in features(h, p, v, s, GOALS))


def test_dataset_feature_matrix_is_the_runtime_definition(small_dataset):
    rows = np.flatnonzero(small_dataset.mask("train"))[:50]
    X = small_dataset.feature_matrix(rows)
    goals = [tuple(g) for g in small_dataset.goal_positions]
    for x_row, (h, p, v, s) in zip(X, small_dataset.inputs(rows)):
        assert list(x_row) == features(h, p, v, s, goals)


def test_the_recognizers_generated_scores_are_the_definition(small_dataset, small_model):
    """The generated straight-line scores equal W features() + b bit for bit, on a goal too."""
    from operator import mul

    from proactive_hri.runtime.intent import LdaRecognizer

    goals = [tuple(g) for g in small_dataset.goal_positions]
    rec = LdaRecognizer(small_model, goals, 1.5)
    rows = np.arange(0, len(small_dataset.samples), 7)
    samples = list(small_dataset.inputs(rows)) + [((3.0, 1.0, 0.0), (*goals[1], 0.0), (0.1, 0.0, 0.0), (0.0, 0.0, 0.0))]
    for h, p, v, s in samples:
        rec(h, p, v, s)
        x = features(h, p, v, s, goals)
        assert rec.last_scores == [b + sum(map(mul, w, x)) for w, b in zip(small_model.coef, small_model.intercept)]
        assert rec.last_features == x
