"""Many angles' cos and sin with libm's bits, by numpy where it calls libm, one by one otherwise."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from proactive_hri.plant import trig
from proactive_hri.plant.trays import TrayBatch
from proactive_hri.runtime.bench.batch import study_trials
from proactive_hri.runtime.trial import build

angles = st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=40)


def _libm(f, values):
    return [math.nan if math.isinf(v) else f(v) for v in values]


def _same(array, expected) -> bool:
    return np.array_equal(array, np.array(expected, dtype=float), equal_nan=True)


@pytest.mark.parametrize("numpy_path", [True, False])
@given(values=angles)
def test_every_angle_gets_libms_bits_and_nan_where_infinite(numpy_path, values):
    if numpy_path and not trig.numpy_is_libm():
        pytest.skip("this numpy's cos and sin are not libm's")
    with pytest.MonkeyPatch.context() as patch, np.errstate(invalid="ignore"):
        patch.setattr(trig, "numpy_is_libm", lambda: numpy_path)
        c, s = trig.cos_sin(np.array(values, dtype=float))
        only_sin = trig.sin(np.array(values, dtype=float))
    assert _same(c, _libm(math.cos, values)) and _same(s, _libm(math.sin, values))
    assert _same(only_sin, _libm(math.sin, values))


def test_the_probe_tells_a_last_bit_apart():
    assert not trig.agrees(lambda x: np.nextafter(np.cos(x), 2.0), math.cos)  # one ulp up, every angle
    nudged = lambda x: np.where(np.arange(len(x)) == 12345, np.nextafter(np.sin(x), 2.0), np.sin(x))
    assert not trig.agrees(nudged, math.sin)  # one angle of the probe's, one ulp


def test_an_infinite_yaw_fails_its_trial_alone():
    """libm's cos raises on an infinite angle, failing a trial of the scalar loop; in the batch the
    same error fails that trial only."""
    worlds = [build(c)[3] for c in study_trials(3)]
    batch = TrayBatch(worlds)
    batch.reset()
    failed = []
    with np.errstate(all="ignore"):
        batch.step(0.002, np.zeros((3, 3)), lambda row, exc: failed.append((row, exc)))
        batch.pose[2, 1] = math.inf
        batch._angles(lambda row, exc: failed.append((row, exc)))
    batch.close()
    assert [(row, type(exc), str(exc)) for row, exc in failed] == [(1, ValueError, "math domain error")]
    with pytest.raises(ValueError, match="math domain error"):
        math.cos(math.inf)
