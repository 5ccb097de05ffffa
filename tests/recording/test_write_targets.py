"""Where a recording is written when its name is a symlink or a device: the link's file, the link kept;
a device written into, never renamed onto (as root, a rename would replace /dev/null itself)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from proactive_hri.runtime.recording import read_recording
from proactive_hri.runtime.trial import run_trial
from proactive_hri.runtime.config import load_trial_config

ROOT = Path(__file__).resolve().parents[2]
TRIAL = ROOT / "specs" / "trials" / "kcg.yaml"


@pytest.fixture(scope="module")
def recorded():
    config = load_trial_config(TRIAL)
    config.duration = 1.0
    return run_trial(config, record=True)


def _write(result, path):
    from proactive_hri.runtime.recording.metadata import trial_record

    return result.recorder.write(path, *trial_record(result))


def test_a_symlinks_file_is_written_and_the_link_kept(recorded, tmp_path):
    (tmp_path / "elsewhere").mkdir()
    target = tmp_path / "elsewhere" / "trial.mcap"
    link = tmp_path / "trial.mcap"
    link.symlink_to(target)
    _write(recorded, link)
    assert link.is_symlink() and target.is_file()
    assert len(read_recording(target).table()["t_s"]) == len(recorded.recorder)
    assert sorted(p.name for p in target.parent.iterdir()) == ["trial.mcap"]  # no part file left


def test_a_device_is_written_into_never_renamed_onto(recorded, tmp_path):
    link = tmp_path / "null.mcap"
    link.symlink_to(os.devnull)
    _write(recorded, link)
    assert link.is_symlink() and Path(os.devnull).is_char_device()
    assert not list(Path(os.devnull).parent.glob("null*.part"))


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full")
def test_a_full_device_is_one_line_and_stays_a_device(tmp_path):
    link = tmp_path / "full.mcap"
    link.symlink_to("/dev/full")
    out = subprocess.run([sys.executable, "-m", "proactive_hri", "run", str(TRIAL), "--record", str(link)],
                         capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert out.returncode == 1, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr, out.stderr
    assert Path("/dev/full").is_char_device() and link.is_symlink()
