"""The README is true: its trial config runs, its CLI table names real commands, its make targets exist."""

import re
from pathlib import Path

import pytest

from proactive_hri.runtime.cli.main import COMMANDS
from proactive_hri.runtime.config import load_trial_config
from proactive_hri.runtime.trial import run_trial

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()


def yaml_blocks():
    return re.findall(r"```yaml\n(.*?)```", README, flags=re.S)


def test_the_trial_config_of_the_readme_runs(tmp_path):
    text = yaml_blocks()[0]
    assert text.startswith("# specs/trials/")
    path = tmp_path / "trial.yaml"
    path.write_text(text)
    result = run_trial(load_trial_config(path), record=False)
    assert result.outcome != "no-grasp" and result.duration_s > 0


def test_every_command_in_the_readme_exists():
    named = set(re.findall(r"^\| `proactive (\w[\w-]*)", README, flags=re.M))
    assert named and named <= set(COMMANDS), named - set(COMMANDS)


@pytest.mark.parametrize("target", ["run", "test"])
def test_the_quick_start_targets_exist(target):
    assert re.search(rf"^{target}:", (ROOT / "Makefile").read_text(), flags=re.M)
    assert f"make {target}" in README
