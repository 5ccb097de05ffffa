"""The run-time recogniser: same decisions as scikit-learn, idle gate, non-finite input, speed."""

import math

import numpy as np
import pytest
from sklearn.discriminant_analysis import LinearDiscriminantAnalysis

from proactive_hri.plant.goals import GoalLayout
from proactive_hri.runtime.intent import LdaRecognizer
from proactive_hri.runtime.intent.dataset import Dataset
from proactive_hri.runtime.intent.train import train


def _sklearn_fit(dataset):
    rows = dataset.mask("train")
    return LinearDiscriminantAnalysis(solver="svd", tol=1e-4).fit(dataset.feature_matrix(rows), dataset.labels(rows))


def test_decisions_and_probabilities_match_scikit_learn(small_dataset, small_model):
    lda = _sklearn_fit(small_dataset)
    rows = np.flatnonzero(small_dataset.mask("test", action_only=False))
    X = small_dataset.feature_matrix(rows)
    rec = LdaRecognizer(small_model, small_dataset.goal_positions, 0.0)
    ours, probs = [], []
    for h, p, v, s in small_dataset.inputs(rows):
        ours.append(rec(h, p, v, s))
        probs.append(rec.probabilities())
    assert ours == lda.predict(X).tolist()
    np.testing.assert_allclose(probs, lda.predict_proba(X), rtol=1e-6, atol=1e-9)


def test_idle_below_the_threshold_and_scores_kept(small_model):
    rec = LdaRecognizer(small_model, GoalLayout().positions, 1.5)
    assert rec((1.0, 1.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)) is None  # |F_H| = 1.41 N
    assert rec.last_scores is not None and len(rec.last_scores) == 3
    assert rec((1.5, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)) is not None
    assert not rec.safety_flag


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("where", range(4))
def test_non_finite_input_is_idle_with_the_safety_flag_never_an_exception(small_model, bad, where):
    rec = LdaRecognizer(small_model, GoalLayout().positions, 1.5)
    args = [[5.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.0, 0.0]]
    args[where][0] = bad
    assert rec(*map(tuple, args)) is None
    assert rec.safety_flag and rec.nonfinite_samples == 1
    assert rec.probabilities() is None
    assert rec((5.0, 0.0, 0.0), (0.1, 0.0, 0.0), (0.1, 0.0, 0.0), (0.0, 0.0, 0.0)) is not None
    assert rec.safety_flag  # stays set until reset()
    rec.reset()
    assert not rec.safety_flag


def test_two_goals_work_too(tmp_path):
    """scikit-learn keeps one row for two classes; the model stores two and decides the same."""
    rng = np.random.default_rng(0)
    goals = GoalLayout(angles_deg=(-30.0, 30.0)).positions
    n = 200
    samples = np.zeros((2 * n, 18))
    for g in (0, 1):
        gx, gy = goals[g]
        block = samples[g * n:(g + 1) * n]
        block[:, 1] = 4 * gx / 0.5 + rng.normal(0, 0.5, n)
        block[:, 2] = 4 * gy / 0.5 + rng.normal(0, 0.5, n)
        block[:, 7] = block[:, 1] / 30 + rng.normal(0, 0.01, n)
        block[:, 8] = block[:, 2] / 30 + rng.normal(0, 0.01, n)
        block[:, 10:13] = rng.normal(0, 0.3, (n, 3))
        block[:, 9] = rng.normal(0, 0.05, n)
        block[:, 15], block[:, 16], block[:, 17] = g, g, 1
    trials = [{"name": f"t{g}", "split": "train", "rows": [g * n, (g + 1) * n], "action": {"first": 0, "stop": n},
               "goal": f"g{g + 1}"} for g in (0, 1)]
    ds = Dataset(samples, trials, [list(p) for p in goals], {}, 250.0, {"idle_force": 1.5})
    model = train(ds)
    assert len(model.coef) == 2
    lda = _sklearn_fit(ds)
    rec = LdaRecognizer(model, goals, 0.0)
    rows = np.arange(2 * n)
    ours = [rec(h, p, v, s) for h, p, v, s in ds.inputs(rows)]
    assert ours == lda.predict(ds.feature_matrix(rows)).tolist()

