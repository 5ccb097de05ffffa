"""The plant's optional force-sensor noise (TrayParams.sensor_noise) and the folded standardisation."""

import numpy as np
import pytest

from proactive_hri.plant.errors import PlantConfigError
from proactive_hri.plant.goals import GoalLayout
from proactive_hri.plant.protocol import Pose, Twist
from proactive_hri.plant.tray import TrayParams, TrayWorld
from proactive_hri.runtime.intent.train import _integrated_time


def _readings(noise, seed=3, steps=50):
    world = TrayWorld(TrayParams(sensor_noise=noise, sensor_torque_noise=noise / 10), GoalLayout(), None,
                      np.random.default_rng(np.random.SeedSequence(seed)))
    world.reset(Pose())
    out = []
    for _ in range(steps):
        world.command(Twist())
        world.step(1 / 500)
        s = world.read()
        out.append(tuple(s.robot_wrench) + tuple(s.human_wrench))
    return np.array(out), world


def test_noise_free_by_default_and_seeded():
    quiet, _ = _readings(0.0)
    assert not quiet.any()
    a, _ = _readings(0.2)
    b, _ = _readings(0.2)
    assert np.array_equal(a, b) and a.std() > 0
    assert not np.array_equal(a, _readings(0.2, seed=4)[0])


def test_noise_leaves_the_parent_stream_alone():
    _, w0 = _readings(0.0)
    _, w1 = _readings(0.2)
    assert w0.rng.random() == w1.rng.random()


def test_negative_noise_rejected():
    with pytest.raises(PlantConfigError):
        TrayParams(sensor_noise=-0.1)


def test_integrated_time():
    assert _integrated_time(np.random.default_rng(0).standard_normal(5000)) < 1.5
    smooth = np.convolve(np.random.default_rng(0).standard_normal(5000), np.ones(50) / 50, mode="same")
    assert 30 < _integrated_time(smooth) < 80
