"""The intent dataset: the recogniser's inputs at 250 Hz from every protocol trial, annotated.

On disk a dataset is a directory:

    dataset.json   schema (every column with its unit), goal layout, the protocol that made it,
                   one entry per trial (split, subject, goals, seed, outcome, its rows)
    samples.npz    one float array `samples`, one row per 250 Hz sample, columns as listed
                   (read with allow_pickle=False: nothing in it can execute)
    trials/*.yaml  the trial config of every trial: `proactive run trials/<name>.yaml` re-runs one

Rows hold the recogniser's raw inputs, not features, so features are always computed by the one
definition in `features.py`, at training and at run time alike.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from proactive_hri.config.source import SourceError

from .features import features

FORMAT = "proactive-intent-dataset"
FORMAT_VERSION = 1

COLUMNS = (
    ("t", "s", "time since the start signal"),
    ("FH_x", "N", "filtered human force on the tray, task frame"),
    ("FH_y", "N", "filtered human force on the tray, task frame"),
    ("FH_tz", "N m", "filtered human torque about the handle"),
    ("x", "m", "tray centre, task frame"),
    ("y", "m", "tray centre, task frame"),
    ("yaw", "rad", "tray orientation"),
    ("vx", "m/s", "tray centre velocity, task frame"),
    ("vy", "m/s", "tray centre velocity, task frame"),
    ("wz", "rad/s", "tray yaw rate"),
    ("Fstr_x", "N", "stretch force F_H - F_R, object frame"),
    ("Fstr_y", "N", "stretch force F_H - F_R, object frame"),
    ("Fstr_tz", "N m", "stretch torque, object frame"),
    ("Fact_x", "N", "robot action force F_act, task frame (0 in passive trials)"),
    ("Fact_y", "N", "robot action force F_act, task frame"),
    ("trial", "1", "index into the trial table"),
    ("label", "1", "the human's goal (index), the class to recognise"),
    ("action", "1", "1 in the annotated action phase (the human actively moving the tray), else 0"),
)
COLUMN_NAMES = tuple(name for name, _, _ in COLUMNS)
_C = {name: i for i, name in enumerate(COLUMN_NAMES)}


class DatasetError(SourceError, ValueError):
    """A dataset directory that cannot be used (a `SourceError`: the CLI prints one line)."""


@dataclass
class Dataset:
    samples: np.ndarray  # (n, len(COLUMNS))
    trials: list[dict]
    goal_positions: list[list[float]]
    protocol: dict = field(default_factory=dict)
    rate: float = 250.0
    collection: dict = field(default_factory=dict)  # protocol file name, the trials' idle_force

    def column(self, name: str) -> np.ndarray:
        return self.samples[:, _C[name]]

    def trial_index(self, split: str) -> list[int]:
        return [i for i, t in enumerate(self.trials) if t["split"] == split]

    def mask(self, split: str, action_only: bool = True) -> np.ndarray:
        wanted = np.isin(self.column("trial"), self.trial_index(split))
        return wanted & (self.column("action") == 1) if action_only else wanted

    def inputs(self, rows: np.ndarray):
        """(human_force, pose, twist, stretch) of each row, as the loop hands them to the recogniser."""
        for r in self.samples[rows].tolist():
            yield (r[1], r[2], r[3]), (r[4], r[5], r[6]), (r[7], r[8], r[9]), (r[10], r[11], r[12])

    def feature_matrix(self, rows: np.ndarray) -> np.ndarray:
        goals = [tuple(g) for g in self.goal_positions]
        out = [features(h, p, v, s, goals) for h, p, v, s in self.inputs(rows)]
        return np.array(out, dtype=float).reshape(len(out), -1)

    def labels(self, rows: np.ndarray) -> np.ndarray:
        return self.samples[rows, _C["label"]].astype(int)

    # ---- disk ----
    def save(self, directory: str | Path) -> Path:
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(directory / "samples.npz", samples=self.samples)
        meta = {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "rate_hz": self.rate,
            "columns": [{"name": n, "unit": u, "doc": d} for n, u, d in COLUMNS],
            "goals": {"positions": self.goal_positions},
            "protocol": self.protocol,
            "collection": self.collection,
            "trials": self.trials,
        }
        (directory / "dataset.json").write_text(json.dumps(meta, indent=1, allow_nan=False) + "\n", encoding="utf-8")
        return directory

    @classmethod
    def load(cls, directory: str | Path) -> "Dataset":
        directory = Path(directory)
        meta_path, data_path = directory / "dataset.json", directory / "samples.npz"
        if not meta_path.is_file():
            raise DatasetError(f"{directory}: no intent dataset here (collect one: proactive intent collect specs/intent/train.yaml)")
        try:
            meta = json.loads(meta_path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, ValueError) as exc:
            raise DatasetError(f"{meta_path}: corrupt dataset description ({exc}); collect it again") from None
        if not isinstance(meta, dict) or meta.get("format") != FORMAT or meta.get("format_version") != FORMAT_VERSION:
            raise DatasetError(f"{meta_path}: not an intent dataset of format {FORMAT} version {FORMAT_VERSION}")
        names = [c.get("name") for c in meta.get("columns", [])]
        if names != list(COLUMN_NAMES):
            raise DatasetError(f"{meta_path}: columns {names} differ from this runtime's {list(COLUMN_NAMES)}; collect it again")
        try:
            with np.load(data_path, allow_pickle=False) as npz:
                samples = np.asarray(npz["samples"], dtype=float)
        except (OSError, ValueError, KeyError) as exc:
            raise DatasetError(f"{data_path}: cannot read the samples ({exc}); collect it again") from None
        if samples.ndim != 2 or samples.shape[1] != len(COLUMNS):
            raise DatasetError(f"{data_path}: samples have shape {samples.shape}, expected (n, {len(COLUMNS)})")
        return cls(samples, list(meta["trials"]), [list(g) for g in meta["goals"]["positions"]], meta.get("protocol", {}),
                   float(meta.get("rate_hz", 250.0)), dict(meta.get("collection", {})))
