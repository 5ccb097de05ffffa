"""`proactive intent train`: fit scikit-learn's LDA on the training trials' action phases.

The fit is deterministic (LDA has no random state); the dataset's trial seeds come from the
protocol's seed, so the same protocol file gives the same model, coefficient for coefficient.
The fitted coefficients are copied into an `IntentModel` (plain floats), which is what the
run-time recogniser evaluates; scikit-learn is not needed to run a trial.
"""

from __future__ import annotations

import numpy as np

from proactive_hri.config.source import SourceError

from .dataset import Dataset
from .evaluate import evaluate
from .features import FEATURE_VERSION
from .model import IntentModel


class TrainingError(SourceError, ValueError):
    """The dataset cannot train a model (a goal without samples, no action phases)."""


def _lda(training: dict, shrinkage=None):
    from sklearn.discriminant_analysis import LinearDiscriminantAnalysis  # scikit-learn only for training

    solver = training.get("solver", "svd")
    kwargs = {"solver": solver, "tol": float(training.get("tol", 1e-4))}
    if solver == "eigen":
        kwargs["shrinkage"] = training.get("shrinkage") if shrinkage is None else shrinkage
    return LinearDiscriminantAnalysis(**kwargs)


def _standardiser(X: np.ndarray):
    """Per-feature mean and standard deviation of the training samples (a constant feature keeps scale 1)."""
    mean, scale = X.mean(axis=0), X.std(axis=0)
    scale[scale < 1e-12] = 1.0
    return mean, scale


def _integrated_time(z: np.ndarray) -> float:
    """Integrated autocorrelation time of one series, in samples (Sokal's automatic window: the
    smallest lag window M with M >= 5 tau(M))."""
    n = len(z)
    z = z - z.mean()
    if n < 4 or z.std() < 1e-12:
        return 1.0
    f = np.fft.rfft(z, 2 * n)
    ac = np.fft.irfft(f * np.conj(f))[:n]
    ac = ac / ac[0]
    partial = 1.0 + 2.0 * np.cumsum(ac[1:])
    window = np.arange(1, n)
    ok = window >= 5.0 * partial
    return float(partial[np.argmax(ok)] if ok.any() else partial[-1])


def ess_ledoit_wolf(X: np.ndarray, y: np.ndarray, groups: np.ndarray) -> dict:
    """The Ledoit-Wolf shrinkage of the pooled within-class covariance, for the samples' effective
    size. Ledoit-Wolf's formula assumes independent samples; at 250 Hz of 5 Hz-filtered signals
    consecutive samples are nearly copies, which makes scikit-learn's `shrinkage="auto"` ~100x too
    small. So: tau, the median integrated autocorrelation time of the standardised features over
    the train trials; every trial's samples thinned to one per tau; the Ledoit-Wolf shrinkage of
    those, centred per class and standardised (as scikit-learn's `auto` does)."""
    from sklearn.covariance import ledoit_wolf_shrinkage  # scikit-learn only for training

    Z = (X - X.mean(axis=0)) / np.where(X.std(axis=0) < 1e-12, 1.0, X.std(axis=0))
    taus = [_integrated_time(Z[groups == g, j]) for g in np.unique(groups) for j in range(Z.shape[1])
            if Z[groups == g, j].std() > 1e-12]
    tau = max(1.0, float(np.median(taus)))
    step = max(1, int(round(tau)))
    parts = []
    for g in np.unique(groups):
        for k in np.unique(y[groups == g]):
            rows = Z[(groups == g) & (y == k)][::step]
            parts.append((rows, k))
    thinned = {k: np.concatenate([r for r, c in parts if c == k]) for k in np.unique(y)}
    centred = np.concatenate([v - v.mean(axis=0) for v in thinned.values()])
    centred = centred / np.where(centred.std(axis=0) < 1e-12, 1.0, centred.std(axis=0))
    shrinkage = float(ledoit_wolf_shrinkage(centred, assume_centered=True))
    return {"chosen": round(shrinkage, 6), "criterion": "Ledoit-Wolf at the effective sample size (train split only)",
            "autocorrelation_time_samples": round(tau, 3), "effective_samples": int(len(centred))}


def train(dataset: Dataset, training: dict | None = None, idle_force: float | None = None) -> IntentModel:
    """Fit on the action-phase samples of the train trials; scores on every split."""
    import sklearn  # scikit-learn only for training

    training = dict(training if training is not None else dataset.protocol.get("training") or {})
    training.setdefault("solver", "svd")
    training.setdefault("tol", 1e-4)
    n_goals = len(dataset.goal_positions)
    rows = dataset.mask("train")
    if not rows.any():
        raise TrainingError("the dataset has no action-phase samples in train trials (check the protocol's annotation)")
    X, y = dataset.feature_matrix(rows), dataset.labels(rows)
    missing = sorted(set(range(n_goals)) - set(y.tolist()))
    if missing:
        raise TrainingError(f"no training samples of goal(s) {', '.join(f'g{g + 1}' for g in missing)}: "
                            "every goal needs train trials (passive.trials_per_subject)")
    selection = None
    if training.get("shrinkage") == "ledoit-wolf-ess":
        selection = ess_ledoit_wolf(X, y, dataset.column("trial")[rows].astype(int))
    shrinkage = None if selection is None else selection["chosen"]
    if training.get("standardize"):
        f_mean, f_scale = _standardiser(X)
    else:
        f_mean, f_scale = np.zeros(X.shape[1]), np.ones(X.shape[1])
    lda = _lda(training, shrinkage).fit((X - f_mean) / f_scale, y)
    # Fold the standardisation into the weights: W z + b with z = (x - mean) / scale is
    # (W / scale) x + (b - W (mean / scale)), so the run-time recogniser still evaluates W x + b.
    W = lda.coef_ / f_scale
    coef = W.tolist()
    intercept = (lda.intercept_ - lda.coef_ @ (f_mean / f_scale)).tolist()
    if n_goals == 2:  # scikit-learn keeps one row for two classes: score(g2) - score(g1)
        coef, intercept = [[0.0] * len(coef[0]), coef[0]], [0.0, intercept[0]]
    n_comp = min(2, n_goals - 1)
    # The plot's axes in raw feature units: z = (x - mean) @ scalings.
    if training["solver"] == "svd":
        mean = (f_mean + lda.xbar_ * f_scale).tolist()
    else:
        mean = f_mean.tolist()
    scalings = (np.asarray(lda.scalings_)[:, :n_comp] / f_scale[:, None]).tolist()
    if idle_force is None:  # the trials' idle_force parameter (behaviours/common.yaml), recorded at collection
        idle_force = dataset.collection.get("idle_force")
    if idle_force is None:
        raise TrainingError("the dataset does not record the idle threshold; pass idle_force")
    idle = float(idle_force)
    counts = {split: len(dataset.trial_index(split)) for split in ("train", "test", "active")}
    model = IntentModel(
        coef=tuple(tuple(float(v) for v in r) for r in coef),
        intercept=tuple(float(v) for v in intercept),
        classes=tuple(range(n_goals)),
        goal_positions=tuple(tuple(float(v) for v in g) for g in dataset.goal_positions),
        idle_force=idle,
        feature_version=FEATURE_VERSION,
        projection_mean=tuple(float(v) for v in mean),
        projection=tuple(tuple(float(v) for v in r) for r in scalings),
        explained_variance=tuple(float(v) for v in np.asarray(lda.explained_variance_ratio_)[:n_comp]),
        training={
            "protocol": dataset.protocol,
            "dataset": {"trials": counts, "train_samples": int(rows.sum()), "rate_hz": dataset.rate, **dataset.collection},
            "lda": {"library": "scikit-learn", "estimator": "LinearDiscriminantAnalysis", **training,
                    **({} if selection is None else {"shrinkage_selection": selection})},
            **({"standardisation": {"mean": f_mean.tolist(), "scale": f_scale.tolist()}} if training.get("standardize") else {}),
            "versions": {"scikit-learn": sklearn.__version__, "numpy": np.__version__},
        },
    )
    stable = float((dataset.protocol.get("evaluation") or {}).get("stable_time", 0.2))
    scores = evaluate(model, dataset, stable_time=stable)
    return IntentModel(**{**model.__dict__, "scores": scores})
