"""Shared fixtures: one small scripted-partner dataset and its model, built once per session."""

from pathlib import Path

import pytest

HERE = Path(__file__).parent
PROTOCOL = HERE / "scripted_protocol.yaml"


@pytest.fixture(scope="session")
def small_dataset_dir(tmp_path_factory):
    from proactive_hri.runtime.study.collect import collect

    directory = tmp_path_factory.mktemp("intent") / "dataset"
    collect(PROTOCOL, directory)
    return directory


@pytest.fixture(scope="session")
def small_dataset(small_dataset_dir):
    from proactive_hri.runtime.intent.dataset import Dataset

    return Dataset.load(small_dataset_dir)


@pytest.fixture(scope="session")
def small_model(small_dataset):
    from proactive_hri.runtime.intent.train import train

    return train(small_dataset)
