"""Shared fixtures of the partner tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from proactive_hri.plant.humans import HumanParams, Population
from proactive_hri.config.source import load_yaml
from proactive_hri.runtime.partner_files import plain_sources  # the sources as the runtime hands a population on

POPULATION = Path(__file__).resolve().parents[2] / "specs" / "humans" / "population.yaml"


@pytest.fixture(scope="module")
def params() -> HumanParams:
    """The shipped typical subject with every random departure and the grasp switched off: the laws alone."""
    values = Population(plain_sources(load_yaml(POPULATION))).values("typical")
    values.update(swap_prob=0.0, indecision_prob=0.0, gait_amplitude=0.0, grasp_force=0.0, perception_noise=0.0)
    return HumanParams.from_mapping(values)
