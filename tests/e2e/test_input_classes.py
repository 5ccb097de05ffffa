"""Classes of hostile input that hung, crashed or were accepted: each is one line, exit 2, promptly.

A FIFO (or device) given as any input file, numbers too large for their use, and messages that
must point at the user's own line. Run as a user runs them, through the command line.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TRIALS = ROOT / "specs" / "trials"


def proactive(*args, cwd, timeout=60):
    return subprocess.run([sys.executable, "-m", "proactive_hri", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd)


def _one_line_exit_2(out, *expected):
    text = out.stdout + out.stderr
    assert out.returncode == 2, text
    assert "Traceback" not in text, text
    for word in expected:
        assert word in text, text


# ---- a FIFO given as any file: refused at once, never read (a read would block forever) ----
FIFO_USES = {
    "check": lambda f: ["check", f],
    "run": lambda f: ["run", f],
    "study": lambda f: ["study", f, "--out", "out"],
    "diagram": lambda f: ["diagram", f, "--format", "mermaid"],
    "baseline": lambda f: ["baseline", f, "--out", "out"],
    "hardware": lambda f: ["run", TRIALS / "ur10e_kcg.yaml", "--hardware", f, "--dry-run", "--host", "127.0.0.1"],
    "intent protocol": lambda f: ["intent", "collect", f, "--out", "out"],
    "intent model": lambda f: ["intent", "evaluate", "--model", f, "--data", "out", "--plot", ""],
    # a recording is read whole: a FIFO named .mcap must be refused before the read, not during it
    "replay": lambda f: ["replay", f],
    "view": lambda f: ["view", f, "--port", "0"],
    "export": lambda f: ["export", f, "--format", "csv", "-o", "out.csv"],
}
RECORDING_USES = {"replay", "view", "export"}


@pytest.mark.parametrize("use", sorted(FIFO_USES))
def test_a_fifo_given_as_an_input_file_is_refused_not_read(tmp_path, use):
    fifo = tmp_path / ("input.mcap" if use in RECORDING_USES else "input.yaml")
    os.mkfifo(fifo)
    out = proactive(*FIFO_USES[use](fifo), cwd=tmp_path, timeout=30)  # a hang is a TimeoutExpired
    _one_line_exit_2(out, "regular file")


@pytest.mark.parametrize("key, line, message", [("population", "population: input.yaml", "regular file"),
                                                ("chart", "behaviour: ./input.yaml", "input.yaml")])
def test_a_fifo_named_inside_a_config_is_refused_not_read(tmp_path, key, line, message):
    os.mkfifo(tmp_path / "input.yaml")
    text = (TRIALS / "soft_vs_soft_diff.yaml").read_text()
    text = text.replace("population: population", line) if key == "population" else text.replace("behaviour: soft", line)
    (tmp_path / "trial.yaml").write_text(text)
    out = proactive("check", "trial.yaml", cwd=tmp_path, timeout=30)
    _one_line_exit_2(out, message)


def test_a_fifo_beside_a_users_chart_is_not_read(tmp_path):
    """The trial fingerprints the YAML files beside its chart: a FIFO among them is skipped, not read."""
    os.mkfifo(tmp_path / "junk.yaml")
    chart = (ROOT / "behaviours" / "kcg.yaml").read_text().replace("statechart: kcg", "statechart: mine")
    (tmp_path / "mine.yaml").write_text(chart)
    (tmp_path / "trial.yaml").write_text((TRIALS / "kcg.yaml").read_text().replace("behaviour: kcg", "behaviour: mine"))
    out = proactive("run", "trial.yaml", cwd=tmp_path, timeout=30)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "tray on g2" in out.stdout
