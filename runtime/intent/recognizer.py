"""The run-time LDA recogniser: features, then `scores = W x + b`, then the best goal or idle.

Called by the loop at 250 Hz as `recognizer(human_force, pose, twist, stretch) -> goal | None`.
It never raises on a sample: non-finite input gives idle (None) and sets `safety_flag`.

The laws are `features.goal_features` and `score` below; the lock-step engine runs both over its
trials' arrays. One trial's scores are computed by a function generated from the model when the
recogniser is built: `goal_features`' float form written out for each goal, then `score` written
out straight-line with the weights and intercepts as constants (bit-identical, tested), at
less than half the cost of looping over goals and rows; numpy is slower still for 13 features and
3 goals (both measured by `proactive bench`, see runtime/intent/README.md).
"""

from __future__ import annotations

import functools
import math

from proactive_hri.plant.kernel import FLOATS, law, written_out

from .features import features, goal_features
from .model import IntentModel, IntentModelError

GOAL_TOLERANCE = 1e-3  # m: goal positions of the model and the layout must agree this well


def score(b, weights, x, ops=FLOATS):
    """One goal's LDA score: b + (w_0 x_0 + w_1 x_1 + ...), added left to right (as `sum` and the
    generated scorer add them; never a reduction, which may pair them)."""
    terms = ops.products(weights, x)
    total = terms[0]
    for term in terms[1:]:
        total = total + term
    return b + total


@law
def likeliest(values, ops):
    """The index of the largest of `values`, the first of equals (as `max` and `argmax` pick it): of
    one trial's list, or per trial of (n, trials) arrays."""
    best, top = 0, values[0]
    for i in range(1, len(values)):
        v = values[i]
        more = v > top
        best = ops.where(more, i, best)
        top = ops.where(more, v, top)
    return best


@law
def decision(scores, fx, fy, idle2, ops):
    """Whether a sample's scores are finite, and the goal they recognise (-1: none): none where they
    are not (the safety flag's case) or where the human is idle (|F_H|^2 below `idle2`)."""
    total = scores[0]
    for g in range(1, len(scores)):  # their sum, left to right
        total = total + scores[g]
    finite = ops.isfinite(total)
    idle = fx * fx + fy * fy < idle2
    moving = ops.invert(idle)
    decided = finite & moving
    best, nothing = likeliest(scores, ops), -1
    return finite, ops.where(decided, best, nothing)


class LdaRecognizer:
    name = "lda"

    def __init__(self, model: IntentModel, goal_positions, idle_force: float):
        goals = tuple((float(x), float(y)) for x, y in goal_positions)
        if len(goals) != model.n_goals:
            raise IntentModelError(
                f"the intent model was trained for {model.n_goals} goals, the trial's layout has {len(goals)}; "
                "train a model for this layout (proactive intent collect/train) and set the intent_model parameter"
            )
        for i, ((mx, my), (gx, gy)) in enumerate(zip(model.goal_positions, goals)):
            if math.hypot(mx - gx, my - gy) > GOAL_TOLERANCE:
                raise IntentModelError(
                    f"the intent model's goal g{i + 1} is at ({mx:.3f}, {my:.3f}) m, the trial's at ({gx:.3f}, {gy:.3f}) m; "
                    "train a model for this layout (proactive intent collect/train) and set the intent_model parameter"
                )
        if not idle_force >= 0:
            raise ValueError(f"idle_force must be >= 0 N, got {idle_force}")
        self.model = model
        self.goals = goals
        self.idle_force = float(idle_force)
        self._idle2 = self.idle_force * self.idle_force
        self._rows = tuple(zip(model.coef, model.intercept))
        self.scores_source = scores_source(goals, self._rows)
        self._scores = _compiled_scores(self.scores_source)
        self.reset()

    def reset(self) -> None:
        self._last_input: tuple | None = None
        self.last_scores: list[float] | None = None
        self.safety_flag = False  # set by any non-finite sample since reset(); stays set
        self.nonfinite_samples = 0

    @property
    def last_features(self) -> list[float] | None:
        """The feature vector of the last sample (computed on demand: the decision does not build it)."""
        return None if self._last_input is None else features(*self._last_input, self.goals)

    def __call__(self, human_force, pose, twist, stretch) -> int | None:
        self._last_input = (human_force, pose, twist, stretch)
        self.last_scores = scores = self._scores(human_force, pose, twist, stretch)
        finite, intent = decision.floats(scores, human_force[0], human_force[1], self._idle2, FLOATS)
        if not finite:
            self.safety_flag = True
            self.nonfinite_samples += 1
        return None if intent < 0 else intent

    def decide(self, x) -> int:
        """The goal for a feature vector, ignoring the idle gate (for evaluation)."""
        scores = [score(b, w, x) for w, b in self._rows]
        return scores.index(max(scores))

    def probabilities(self) -> list[float] | None:
        """Posterior of each goal (softmax of the last scores, as scikit-learn's predict_proba)."""
        scores = self.last_scores
        if scores is None or not math.isfinite(sum(scores)):
            return None
        top = max(scores)
        e = [math.exp(s - top) for s in scores]
        total = sum(e)
        return [v / total for v in e]


@functools.lru_cache(maxsize=16)
def _compiled_scores(source: str):
    """The function `source` defines, compiled once per process, not once per trial."""
    namespace = {"FLOATS": FLOATS}
    exec(compile(source, "<scores generated from an intent model>", "exec"), namespace)
    return namespace["scores"]


@functools.lru_cache(maxsize=16)
def scores_source(goals: tuple, rows: tuple) -> str:
    """Python source of `scores(human_force, pose, twist, stretch) -> [score per goal]`.

    Goal i's features are `goal_features` written out with the goal's position; each score is
    `score` written out, b_j + (w_j0 x_0 + w_j1 x_1 + ...) added left to right. Only floats are
    formatted into it (repr round-trips exactly).
    """
    n = len(goals)
    lines = [
        "def scores(human_force, pose, twist, stretch):",
        "    fx, fy = human_force[0], human_force[1]",
        "    x, y = pose[0], pose[1]",
        "    vx, vy = twist[0], twist[1]",
    ]
    for i, (gx, gy) in enumerate(goals):
        args = dict(fx="fx", fy="fy", vx="vx", vy="vy", x="x", y="y", gx=repr(float(gx)), gy=repr(float(gy)), ops="FLOATS")
        lines += ["    " + line for line in written_out(goal_features, args, f"_{i}", f"f{i}, v{i}, p{i}")]
    x = [f"f{i}" for i in range(n)] + [f"v{i}" for i in range(n)] + [f"p{i}" for i in range(n)]
    x += ["stretch[0]", "stretch[1]", "stretch[2]", "twist[2]"]
    terms = [" + ".join(f"{float(w)!r} * {name}" for w, name in zip(row, x)) for row, _ in rows]
    lines.append("    return [" + ", ".join(f"{float(b)!r} + ({t})" for (_, b), t in zip(rows, terms)) + "]")
    return "\n".join(lines) + "\n"
