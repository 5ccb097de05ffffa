"""How long the recogniser takes per 250 Hz sample: features + `W x + b` + argmax + idle gate.

Measured on the inputs of a real trial (the KCG demo trial, recorded), so idle and active
samples come in their natural mix; every sample computes the features and scores either way.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from ..intent.features import features

# Each bench imports what it measures when it runs: `proactive bench` loads only the figures asked for.


def trial_inputs(result) -> list[tuple]:
    """(human_force, pose, twist, stretch) of every recorded 500 Hz step of a trial."""
    from ..control.recorder import COLUMNS

    data = result.recorder.data
    idx = [COLUMNS.index(n) for n in ("FH_x", "FH_y", "FH_tz", "x", "y", "yaw", "vx", "vy", "wz", "Fstr_x", "Fstr_y", "Fstr_tz")]
    return [(tuple(r[0:3]), tuple(r[3:6]), tuple(r[6:9]), tuple(r[9:12])) for r in data[:, idx].tolist()]


def us_per_sample(call, inputs, repeat: int = 5) -> float:
    """Median over `repeat` passes of the mean cost of `call(*sample)`, in microseconds."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        for sample in inputs:
            call(*sample)
        times.append((time.perf_counter() - start) / len(inputs))
    return statistics.median(times) * 1e6


def numpy_variant(recognizer):
    """The same decision with numpy (`W @ x + b`), for comparison only."""
    W, b = np.array(recognizer.model.coef), np.array(recognizer.model.intercept)
    goals = recognizer.goals

    def decide(h, p, v, s):
        return int(np.argmax(W @ np.array(features(h, p, v, s, goals)) + b))

    return decide


def recognizer_us(config=None, repeat: int = 5) -> dict:
    """µs per sample of the trial's recogniser, and of a numpy variant of the same decision."""
    from ..config import load_trial_config
    from ..paths import specs_dir
    from ..trial import build, run_trial

    config = config or load_trial_config(specs_dir() / "trials" / "kcg.yaml")
    inputs = trial_inputs(run_trial(config))
    recognizer = build(config)[-1].recognizer
    us_per_sample(recognizer, inputs, 1)  # warm-up
    return {"python": us_per_sample(recognizer, inputs, repeat), "numpy": us_per_sample(numpy_variant(recognizer), inputs, repeat)}
