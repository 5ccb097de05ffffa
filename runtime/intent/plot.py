"""The LDA figure: action-phase samples on the model's two leading discriminant components.

The paper's "Visualization of LDA Classification": each goal's samples form a cluster; the
train samples are dots, the test samples crosses. Components: z = (x - mean) @ scalings.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .dataset import Dataset
from .model import IntentModel

MAX_POINTS = 3000  # per split, evenly subsampled, so the file stays small


def project(model: IntentModel, X: np.ndarray) -> np.ndarray:
    if not model.projection:
        raise ValueError("the model has no discriminant axes (projection) to plot")
    return (X - np.asarray(model.projection_mean)) @ np.asarray(model.projection)


def plot_lda(model: IntentModel, dataset: Dataset, path: str | Path, scores: dict | None = None) -> Path:
    import matplotlib  # matplotlib only when a plot is drawn

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(6.4, 5.2), dpi=120)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for split, marker, alpha in (("train", ".", 0.35), ("test", "x", 0.6)):
        rows = np.flatnonzero(dataset.mask(split))
        if len(rows) == 0:
            continue
        rows = rows[np.linspace(0, len(rows) - 1, min(MAX_POINTS, len(rows))).astype(int)]
        z = project(model, dataset.feature_matrix(rows))
        if z.shape[1] == 1:
            z = np.column_stack([z[:, 0], np.zeros(len(z))])
        labels = dataset.labels(rows)
        for g in range(model.n_goals):
            sel = labels == g
            ax.scatter(z[sel, 0], z[sel, 1], s=8 if marker == "." else 14, marker=marker, alpha=alpha,
                       color=colours[g % len(colours)], label=f"g{g + 1} {split}")
    ev = list(model.explained_variance) + [0.0, 0.0]
    ax.set_xlabel(f"LD1 ({ev[0]:.0%} of between-goal variance)")
    ax.set_ylabel(f"LD2 ({ev[1]:.0%})")
    title = "LDA of the intent features, action phases"
    test = (scores or {}).get("test") or {}
    if test.get("accuracy") is not None:
        title += f"\ntest accuracy {test['accuracy']:.2%} (paper: 93.47 %)"
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, markerscale=1.5, ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
