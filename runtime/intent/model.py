"""The intent model file: a trained LDA as plain JSON data, loaded without executing anything.

A model is the linear decision `scores = W x + b` (one row of W and one b per goal), the feature
definition it was trained on, the goal layout, the idle threshold, the training config and its
scores, and the discriminant axes used for plots. Loading checks every field (types, shapes,
finite numbers, feature version) and raises `IntentModelError` naming the file and the field;
the recogniser then checks the model against the trial's goal layout.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from proactive_hri.config.source import MAX_BYTES, SourceError, read_regular
from proactive_hri.config.wording import counted

from ..files import write_atomic
from .features import FEATURE_VERSION, feature_spec

FORMAT = "proactive-intent-lda"
FORMAT_VERSION = 1


class IntentModelError(SourceError, ValueError):
    """A model file that cannot be used; the message names the file, the field and the fix.

    A `SourceError`, so the CLI prints it as one line (exit 2) instead of a traceback."""


@dataclass(frozen=True)
class IntentModel:
    coef: tuple[tuple[float, ...], ...]  # one row per class, one column per feature
    intercept: tuple[float, ...]
    classes: tuple[int, ...]  # goal index of each row: 0 .. n_goals - 1, in order
    goal_positions: tuple[tuple[float, float], ...]  # the layout the features were computed for (m)
    idle_force: float  # N, |F_H| below this was "idle" in training
    feature_version: int = FEATURE_VERSION
    projection_mean: tuple[float, ...] = ()  # LDA xbar: the plot's origin in feature space
    projection: tuple[tuple[float, ...], ...] = ()  # feature -> discriminant components (n_features rows)
    explained_variance: tuple[float, ...] = ()
    training: dict = field(default_factory=dict)  # config, dataset summary, library versions
    scores: dict = field(default_factory=dict)  # accuracies etc. at training time

    @property
    def n_goals(self) -> int:
        return len(self.goal_positions)

    @property
    def feature_names(self) -> list[str]:
        return [name for name, _ in feature_spec(self.n_goals)]

    def to_dict(self) -> dict:
        return {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "feature_version": self.feature_version,
            "features": [{"name": n, "unit": u} for n, u in feature_spec(self.n_goals)],
            "goals": {"names": [f"g{i + 1}" for i in range(self.n_goals)], "positions": [list(p) for p in self.goal_positions]},
            "classes": list(self.classes),
            "coef": [list(r) for r in self.coef],
            "intercept": list(self.intercept),
            "idle_force": self.idle_force,
            "projection": {
                "mean": list(self.projection_mean),
                "scalings": [list(r) for r in self.projection],
                "explained_variance_ratio": list(self.explained_variance),
            },
            "training": self.training,
            "scores": self.scores,
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=1, allow_nan=False) + "\n"

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(path, self.to_json())  # beside and renamed over: a refused write leaves the old model
        return path


REPRODUCTION_RTOL = 1e-9  # rounding noise measured between BLAS builds: ~1e-13; a real change is far larger


def largest_difference(a, b, path: str = "") -> tuple[str, float] | None:
    """Where two models' JSON data differ most: (key path, relative difference of its numbers), or
    (key path, inf) where they differ in anything but a number's last bits; None when identical.

    A regenerated model reproduces the shipped one up to the floating-point rounding of the linear
    algebra library underneath scikit-learn (its last digit or two), so `regenerate --check`
    compares numbers to a relative tolerance and everything else exactly."""
    if isinstance(a, bool) or isinstance(b, bool) or not (isinstance(a, (int, float)) and isinstance(b, (int, float))):
        if isinstance(a, dict) and isinstance(b, dict) and a.keys() == b.keys():
            diffs = [largest_difference(a[k], b[k], f"{path}.{k}" if path else str(k)) for k in a]
        elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
            diffs = [largest_difference(x, y, f"{path}[{i}]") for i, (x, y) in enumerate(zip(a, b))]
        else:
            return None if a == b else (path or "<model>", math.inf)
        diffs = [d for d in diffs if d is not None]
        return max(diffs, key=lambda d: d[1]) if diffs else None
    if a == b:
        return None
    return path, abs(a - b) / max(abs(a), abs(b))


def _reject_constant(name):
    raise ValueError(f"non-finite number {name} (JSON has no NaN or Infinity)")


def load_model(path: str | Path) -> IntentModel:
    """Read and check a model file; `IntentModelError` says what is wrong and where."""
    path = Path(path)
    if not path.exists():
        raise IntentModelError(f"{path}: no such intent model file (train one: proactive intent train)")
    try:
        data = read_regular(path, MAX_BYTES)
        if len(data) > MAX_BYTES:
            raise IntentModelError(f"{path}: larger than {MAX_BYTES} bytes: not an intent model")
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise IntentModelError(f"{path}: cannot read the intent model ({exc})") from None
    except IntentModelError:
        raise
    except SourceError as exc:  # missing, unreadable, or a pipe or device (which would block forever)
        raise IntentModelError(f"{exc.message} (an intent model is a regular JSON file)") from None
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except RecursionError:
        raise IntentModelError(f"{path}: not an intent model: its JSON nests deeper than Python can read") from None
    except ValueError as exc:
        raise IntentModelError(f"{path}: corrupt intent model, not valid JSON ({exc}); regenerate it: proactive intent regenerate") from None
    return model_from_dict(data, str(path))


def model_from_dict(data, source: str = "<model>") -> IntentModel:
    def fail(key, message):
        raise IntentModelError(f"{source}: {key}: {message}")

    if not isinstance(data, dict):
        fail("(top level)", f"expected a JSON object, got {type(data).__name__}")
    if data.get("format") != FORMAT:
        fail("format", f"expected {FORMAT!r}, got {data.get('format')!r}: not an intent model")
    if data.get("format_version") != FORMAT_VERSION:
        fail("format_version", f"this runtime reads version {FORMAT_VERSION}, the file is {data.get('format_version')!r}")
    if data.get("feature_version") != FEATURE_VERSION:
        fail("feature_version", f"the model was trained on feature definition {data.get('feature_version')!r}, "
             f"this runtime computes version {FEATURE_VERSION}; retrain it: proactive intent train")
    for key in ("goals", "classes", "coef", "intercept", "idle_force"):
        if key not in data:
            fail(key, "missing")

    def number(value, key):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            fail(key, f"expected a finite number, got {value!r}")
        return float(value)

    def vector(value, key, length=None):
        if not isinstance(value, list):
            fail(key, f"expected a list of numbers, got {type(value).__name__}")
        if length is not None and len(value) != length:
            fail(key, f"expected {counted(length, 'number')}, got {len(value)}")
        return tuple(number(v, f"{key}[{i}]") for i, v in enumerate(value))

    def matrix(value, key, rows, cols):
        if not isinstance(value, list) or len(value) != rows:
            fail(key, f"expected {counted(rows, 'row')}, "
                      f"got {len(value) if isinstance(value, list) else type(value).__name__}")
        return tuple(vector(r, f"{key}[{i}]", cols) for i, r in enumerate(value))

    goals = data["goals"]
    if not isinstance(goals, dict) or not isinstance(goals.get("positions"), list) or not goals["positions"]:
        fail("goals.positions", "expected a non-empty list of [x, y] goal positions")
    positions = tuple(vector(p, f"goals.positions[{i}]", 2) for i, p in enumerate(goals["positions"]))
    n_goals = len(positions)
    n_feat = len(feature_spec(n_goals))
    if not isinstance(data.get("features", []), list):
        fail("features", f"expected a list of {{name, unit}}, got {type(data['features']).__name__}")
    names = [f.get("name") for f in data.get("features", []) if isinstance(f, dict)]
    if "features" in data and names != [n for n, _ in feature_spec(n_goals)]:
        fail("features", f"names {names} differ from feature version {FEATURE_VERSION} for {n_goals} goals")

    classes = data["classes"]
    if not isinstance(classes, list) or classes != list(range(n_goals)) or any(isinstance(c, bool) for c in classes):
        fail("classes", f"expected the goal indices {list(range(n_goals))} in order, got {classes!r}")
    coef = matrix(data["coef"], "coef", len(classes), n_feat)
    intercept = vector(data["intercept"], "intercept", len(classes))
    idle = number(data["idle_force"], "idle_force")
    if idle < 0:
        fail("idle_force", f"must be >= 0 N, got {idle}")

    projection = data.get("projection") or {}
    if not isinstance(projection, dict):
        fail("projection", "expected an object")
    mean = vector(projection.get("mean", []), "projection.mean", n_feat if projection.get("mean") else 0)
    scalings_raw = projection.get("scalings", [])
    if not isinstance(scalings_raw, list) or (scalings_raw and not isinstance(scalings_raw[0], list)):
        fail("projection.scalings", f"expected {n_feat} rows of numbers, got {type(scalings_raw).__name__}")
    scalings = matrix(scalings_raw, "projection.scalings", n_feat, len(scalings_raw[0])) if scalings_raw else ()
    explained = vector(projection.get("explained_variance_ratio", []), "projection.explained_variance_ratio")
    for key in ("training", "scores"):
        if not isinstance(data.get(key, {}), dict):
            fail(key, "expected an object")
    return IntentModel(
        coef=coef, intercept=intercept, classes=tuple(int(c) for c in classes), goal_positions=positions,
        idle_force=idle, feature_version=FEATURE_VERSION, projection_mean=mean, projection=scalings,
        explained_variance=explained, training=dict(data.get("training", {})), scores=dict(data.get("scores", {})),
    )
