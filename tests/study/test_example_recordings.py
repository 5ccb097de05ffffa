"""A study's examples are recorded in full: each example trial, re-run to draw its figure, is
written as `run --record` writes a trial (every 500 Hz period, every channel) to
DIR/recordings/<trial id>.mcap, and the report names them."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from proactive_hri.runtime.config import trial_config_from
from proactive_hri.runtime.recording import PERIODIC, read_recording
from proactive_hri.runtime.recording.metadata import trial_record
from proactive_hri.runtime.study.config import load_study_config
from proactive_hri.runtime.study.runner import StudyError, StudyRun
from proactive_hri.runtime.trial import run_trial

HERE = Path(__file__).parent
SMALL = HERE / "small.yaml"
EXAMPLES = ["00-001", "00-003"]

pytestmark = pytest.mark.slow


def proactive(*args, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "proactive_hri", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=300, env={**os.environ, "PYTHONWARNINGS": "ignore"})


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """The small study with two examples, run by the CLI from a folder outside the checkout (two
    workers: the examples are drawn, and recorded, in the side process)."""
    folder = tmp_path_factory.mktemp("examples")
    config = folder / "study.yaml"
    config.write_text(SMALL.read_text() + f"examples: {json.dumps(EXAMPLES)}\n")
    done = proactive("study", "study.yaml", "--out", "out", "--workers", "2", "--quiet", cwd=folder)
    assert done.returncode == 0, done.stderr
    return config, folder / "out"


def test_each_example_is_recorded_period_by_period_as_run_record_records_it(study, tmp_path):
    config_path, out = study
    config = load_study_config(config_path)
    assert sorted(p.name for p in (out / "recordings").iterdir()) == [f"{i}.mcap" for i in EXAMPLES]
    for trial in EXAMPLES:
        kept = read_recording(out / "recordings" / f"{trial}.mcap")
        result = run_trial(trial_config_from(config.trial_raw(config.task_by_id(trial)), config.path), record=True)
        fresh = read_recording(result.recorder.write(tmp_path / f"{trial}.mcap", *trial_record(result)))
        periods = len(result.recorder)
        assert periods > 500
        for channel in PERIODIC:  # every period of every channel, byte for byte
            assert kept.counts[channel.topic] == periods
            assert kept.data(channel.topic) == fresh.data(channel.topic), channel.topic
        assert kept.log_times[PERIODIC[0].topic].tolist() == [k * 2_000_000 for k in range(periods)]
        assert kept.metadata["outcome"] == fresh.metadata["outcome"]


def test_the_report_names_the_recordings(study):
    _, out = study
    text = (out / "report.md").read_text()
    for trial in EXAMPLES:
        assert f"[recordings/{trial}.mcap](recordings/{trial}.mcap)" in text
    report = json.loads((out / "report.json").read_text())
    assert report["recordings"] == [f"recordings/{trial}.mcap" for trial in EXAMPLES]


def test_a_recordings_symlink_is_refused_before_anything_is_written(tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "recordings").symlink_to(elsewhere)
    (tmp_path / "study.yaml").write_text(SMALL.read_text())
    done = proactive("study", "study.yaml", "--out", "out", "--quiet", cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        "proactive study: --out out: recordings is not a folder of this study's (a symlink or a file); "
        "remove it or choose another --out"]
    assert list(elsewhere.iterdir()) == [] and sorted(p.name for p in (tmp_path / "out").iterdir()) == ["recordings"]


def test_an_input_inside_the_recordings_folder_is_refused(tmp_path):
    inside = tmp_path / "out" / "recordings"
    inside.mkdir(parents=True)
    (inside / "study.yaml").write_text(SMALL.read_text())
    run = StudyRun(load_study_config(inside / "study.yaml"), tmp_path / "out")
    with pytest.raises(StudyError, match="is an input of the study and one of the files it writes"):
        run._check_inputs_outside(tmp_path / "out")
