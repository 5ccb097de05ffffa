"""A user's own chart is first-class: judged by its own `outcomes:`, its dwell counted by its own
`tags:`, its `constraints:` checked after overrides, and a study over roles of the user's choosing."""

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from proactive_hri.runtime.paths import behaviours_dir

HERE = Path(__file__).parent
SMALL = HERE.parent / "study" / "small.yaml"

CAUTIOUS_OUTCOMES = """outcomes:    # cautious: only the robot's own goal counts, whoever the human is
  - {final: [abort, commit.abort, commit_human.abort, follow.commit.abort], class: abort, reason: overpowered}
  - {final: [stalemate, commit.stalemate, commit_human.stalemate, follow.stalemate, follow.commit.stalemate],
     class: stalemate, reason: stopped}
  - {goal: robot, class: success, reason: the cautious robot reached its own goal}
  - {class: failure, reason: the cautious robot ended elsewhere}
"""


def proactive(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "proactive_hri", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


@pytest.fixture
def charts(tmp_path):
    """A folder with `cautious.yaml` (soft renamed, its own outcomes) beside the charts it uses and includes."""
    folder = tmp_path / "charts"
    folder.mkdir()
    for name in ("common", "kcg", "follower", "soft"):
        shutil.copy(behaviours_dir() / f"{name}.yaml", folder / f"{name}.yaml")
    soft = (behaviours_dir() / "soft.yaml").read_text()
    cautious = re.sub(r"^outcomes:.*?(?=^initial:)", CAUTIOUS_OUTCOMES, soft, flags=re.S | re.M)
    cautious = cautious.replace("statechart: soft", "statechart: cautious")
    assert cautious.count("cautious robot") == 2
    (folder / "cautious.yaml").write_text(cautious)
    plain = re.sub(r"^outcomes:.*?(?=^initial:)", "", soft, flags=re.S | re.M).replace("statechart: soft",
                                                                                         "statechart: plain")
    (folder / "plain.yaml").write_text(plain)
    return folder


def trial(folder: Path, behaviour: str, extra: str = "") -> Path:
    path = folder.parent / f"{Path(behaviour).stem}_trial.yaml"
    path.write_text(f"trial: mine\nbehaviour: charts/{behaviour}\nrobot_goal: g1\nseed: 3\n"
                    "partner: {kind: human, commitment: soft, goal: g1, population: population, subject: 1}\n"
                    f"limits: {{duration: 20}}\n{extra}")
    return path


def test_a_user_chart_is_judged_by_its_own_outcomes(charts):
    out = proactive("run", trial(charts, "cautious.yaml"), "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["behaviour"] == "cautious"
    assert data["class"] == "success" and data["success"] is True
    assert data["reason"] == "the cautious robot reached its own goal"
    assert set(data["dwell_s"]) == {"agreement", "disagreement", "perception"}


def test_a_chart_without_outcomes_runs_and_is_not_judged(charts):
    out = proactive("run", trial(charts, "plain.yaml"), "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["class"] is None and data["success"] is None
    assert data["reason"] == "not judged: 'plain' declares no outcomes"


def test_a_violated_constraint_stops_the_run_and_the_check_at_its_line(charts):
    path = trial(charts, "cautious.yaml", "overrides: {switch_hold: 1.5}\n")
    text = (charts / "cautious.yaml").read_text().splitlines()
    line = next(i for i, l in enumerate(text, 1) if "check: switch_hold < agree_hold" in l)
    override = next(i for i, l in enumerate(path.read_text().splitlines(), 1) if "switch_hold: 1.5" in l)
    # blamed on the override that broke it, naming the chart's constraint at its line
    expected = (f"{path}:{override}:13: constraint `switch_hold < agree_hold` ({charts / 'cautious.yaml'}:{line}:12) "
                "does not hold: switch_hold = 1.5 (overridden), agree_hold = 1")
    for command in ("run", "check"):
        out = proactive(command, path)
        assert out.returncode == 2, out.stdout + out.stderr
        assert "Traceback" not in out.stderr
        assert expected in out.stdout + out.stderr


def test_a_study_over_a_user_role_and_a_shipped_one(charts, tmp_path):
    small = SMALL.read_text()
    population = re.search(r"^population: .*$", small, re.M).group(0)
    limits = "trial:\n  limits: {duration: 12.0}\n"
    study = tmp_path / "mine.yaml"
    study.write_text(f"study: mine\n{population}\ntrials_per_subject: 4\nseed: 7\n"
                     "behaviours: {cautious: charts/cautious.yaml, soft: soft}\n"
                     "roles:\n"
                     "  - {robot: soft, human: soft, trials: 2, different_goals: 1.0}\n"
                     "  - {robot: cautious, human: soft, trials: 2, different_goals: 1.0}\n"
                     "  - {robot: cautious, human: none, trials: 2}\n"
                     "  - {robot: soft, human: hard, trials: 2}\n" + limits)
    out = proactive("study", study, "--out", tmp_path / "out", "--workers", "2", "--quiet", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    rows = [json.loads(line) for line in (tmp_path / "out" / "results.jsonl").read_text().splitlines()]
    assert len(rows) == 8
    assert {(r["robot_role"], r["behaviour"]) for r in rows} == {("cautious", "cautious"), ("soft", "soft")}
    summary = report["points"][0]["summary"]
    assert list(summary["roles"]) == ["cautious", "soft"]  # the order of `behaviours:`
    assert [summary["roles"][r]["trials"] for r in ("cautious", "soft")] == [4, 4]
    for role, o in summary["roles"].items():
        counted = o["success"] + o["failure"] + o["abort"] + o["stalemate"] + o["not_judged"] + o["errors"]
        assert counted == o["trials"]
        assert o["not_judged"] == 0  # every trial of both charts is judged
    cautious = [r for r in rows if r["robot_role"] == "cautious"]
    assert all(r["reason"] in ("the cautious robot reached its own goal", "the cautious robot ended elsewhere",
                               "overpowered", "stopped on no goal") for r in cautious)
    text = (tmp_path / "out" / "report.md").read_text()
    assert "| cautious | charts/cautious.yaml | 4 |" in text and "| soft | soft | 4 |" in text
    assert "parentheses" not in text  # this study declares no reference


def test_a_study_role_naming_no_chart_is_one_line(tmp_path):
    study = tmp_path / "bad.yaml"
    study.write_text(SMALL.read_text().replace("robot: follower", "robot: folower"))
    out = proactive("study", study, "--out", tmp_path / "out", "--quiet")
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "unknown behaviour 'folower'" in out.stderr
    assert f"{study}:" in out.stderr and not (tmp_path / "out").exists()
