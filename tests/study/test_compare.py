"""`--compare SIMDIR`: a simulated study's figures over the same trial ids, in a column beside each
of the report's figures; a folder of another plan is refused in one line naming it; a robot
study's partial report says so plainly."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from proactive_hri.runtime.study.compare import load_compare
from proactive_hri.runtime.study.config import load_study_config
from proactive_hri.runtime.study.report import SIMULATED, write_report
from proactive_hri.runtime.study.runner import StudyError

HERE = Path(__file__).parent
SMALL = HERE / "small.yaml"

pytestmark = pytest.mark.slow


def twelve_trials(seed: int = 7) -> str:
    """The small study doubled: 4 subjects x 3 trials, no reference (so a cell is its figure alone)."""
    text = SMALL.read_text().replace("seed: 7", f"seed: {seed}")
    for role, n in (("hard, human: soft, trials: 2", 4), ("soft, human: soft, trials: 2", 4),
                    ("follower, human: hard, trials: 1", 2), ("soft, human: none, trials: 1", 2)):
        assert role in text
        text = text.replace(role, role.rsplit(" ", 1)[0] + f" {n}")
    return text


def proactive(*args, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "proactive_hri", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=300, env={**os.environ, "PYTHONWARNINGS": "ignore"})


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    """From a folder outside the checkout: the 12-trial study in `sim`, the same plan with another
    seed in `other`."""
    here = tmp_path_factory.mktemp("compare")
    (here / "study.yaml").write_text(twelve_trials())
    (here / "other.yaml").write_text(twelve_trials(seed=8))
    for config, out in (("study.yaml", "sim"), ("other.yaml", "other")):
        done = proactive("study", config, "--out", out, "--workers", "2", "--quiet", cwd=here)
        assert done.returncode == 0, done.stderr
    return here


def tables(markdown: str) -> list[list[list[str]]]:
    """Every Markdown table of a report: its lines' cells, the header first (the |---| line left out)."""
    found, table = [], []
    for line in [*markdown.splitlines(), ""]:
        if line.startswith("|"):
            if not line.startswith("|---"):
                table.append([cell.strip() for cell in line.strip("|").split("|")])
        elif table:
            found.append(table)
            table = []
    return found


def test_a_study_compared_with_itself_has_equal_columns(folders):
    before = (folders / "sim" / "report.md").read_text()
    assert f", {SIMULATED}" not in before and "robot study" not in before  # without --compare, as it was
    done = proactive("study", "study.yaml", "--out", "sim", "--resume", "--compare", "sim", "--quiet", cwd=folders)
    assert done.returncode == 0, done.stderr
    report = json.loads((folders / "sim" / "report.json").read_text())
    assert report["compare"]["label"] == SIMULATED and report["compare"]["rows"] == report["rows"] == 12
    assert report["compare"]["points"] == report["points"]
    assert "session" not in report and "complete" not in report
    found = tables((folders / "sim" / "report.md").read_text())
    assert len(found) >= 5  # outcomes, by commitment, pairings, whose goal won, tagged time, recognition
    compared = 0
    for header, *rows in found:
        pairs = [j for j, head in enumerate(header) if head.endswith(f", {SIMULATED}")]
        assert pairs, header  # every table has its simulated columns
        for j in pairs:
            assert header[j] == f"{header[j - 1]}, {SIMULATED}"  # each beside the figure it repeats
            for row in rows:
                assert row[j] == row[j - 1], (header[j], row)
                compared += 1
    assert compared > 50


def test_the_simulated_column_counts_exactly_the_robot_rows_trials(folders, tmp_path):
    config = load_study_config(folders / "study.yaml")
    simulated = load_compare(config, folders / "sim")
    assert [r["id"] for r in simulated] == config.task_ids()
    subject0 = [r for r in simulated if r["subject"] == 0]
    session = {"plant": "ur", "planned": 12, "done": len(subject0) + 1,
               "skipped": [{"id": "00-004", "reason": "the participant asked for a break"}],
               "sessions": [{"subject": 0, "start": "2026-12-23T18:00:00+00:00", "host": "127.0.0.1",
                             "hardware": "0" * 64}]}
    report = write_report(config, subject0, tmp_path, [], compare=simulated, session=session)
    assert report["complete"] is False and report["session"] == session
    assert report["compare"]["rows"] == len(subject0) == 3
    assert report["compare"]["points"] == report["points"]  # the same three trials, not the study's twelve
    text = (tmp_path / "report.md").read_text()
    assert f"{len(subject0)} of 12 planned trials have a row. **Partial**" in text
    assert "- 00-004: the participant asked for a break" in text
    assert "| 1 | 0 | 2026-12-23T18:00:00+00:00 | 127.0.0.1 |" in text
    whole = write_report(config, simulated, tmp_path, [], session={**session, "done": 12, "skipped": []})
    assert whole["complete"] is True
    assert "Partial" not in (tmp_path / "report.md").read_text()


def test_a_folder_of_another_seed_is_one_line_naming_it(folders):
    before = (folders / "sim" / "report.md").read_bytes()
    done = proactive("study", "study.yaml", "--out", "sim", "--resume", "--compare", "other", "--quiet", cwd=folders)
    assert done.returncode == 2
    (line,) = done.stderr.strip().splitlines()
    # the first line of the log (trials end in any order) and a field the other seed drew otherwise
    assert re.match(r"proactive study: --compare other: results\.jsonl:1: trial 00-\d{3}: \w+ is .+, the plan's is .+ "
                    r"\(11 more lines refused\)", line), line
    assert line.endswith("not a row of this study's plan"), line
    assert (folders / "sim" / "report.md").read_bytes() == before  # nothing rewritten


def test_folders_that_are_no_simulated_study_are_one_line_naming_them(folders, tmp_path):
    config = load_study_config(folders / "study.yaml")
    (tmp_path / "empty").mkdir()
    (tmp_path / "damaged").mkdir()
    (tmp_path / "damaged" / "manifest.json").write_text("{torn")
    (tmp_path / "unstarted").mkdir()
    (tmp_path / "unstarted" / "manifest.json").write_text("{}")
    (tmp_path / "robot").mkdir()
    (tmp_path / "robot" / "manifest.json").write_text('{"plant": "ur"}')
    for name, why in (("missing", "not a folder"), ("empty", "no manifest.json"), ("damaged", "manifest.json is damaged"),
                      ("unstarted", "no results.jsonl"), ("robot", "a robot study's trials")):
        with pytest.raises(StudyError) as raised:
            load_compare(config, tmp_path / name)
        message = str(raised.value)
        assert message.startswith(f"--compare {tmp_path / name}: ") and why in message and "\n" not in message
