"""A 12-trial study folder replayed through other parameters: the table counts the trials that would
have decided differently, per role and pairing, and `--json` gives one line per trial."""

import json
import shutil
from pathlib import Path

import pytest

from proactive_hri.runtime.cli.main import main

STUDY = Path(__file__).with_name("study12.yaml")

pytestmark = pytest.mark.slow  # a whole study, then every trial of it again


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """The study run as a user runs it, from a folder outside the checkout."""
    root = tmp_path_factory.mktemp("study")
    shutil.copy(STUDY, root / STUDY.name)
    import os

    here = os.getcwd()
    os.chdir(root)
    try:
        assert main(["study", STUDY.name, "--out", "out", "--workers", "1"]) == 0
    finally:
        os.chdir(here)
    return root


def _rows(folder):
    return [json.loads(line) for line in (folder / "out" / "results.jsonl").read_text().splitlines()]


def test_raising_F_abort_above_every_stretch_changes_exactly_the_trials_that_aborted(folder, cli, monkeypatch):
    monkeypatch.chdir(folder)
    rows = _rows(folder)
    assert len(rows) == 12
    aborted = [r for r in rows if r["class"] == "abort"]
    assert aborted, "the study must hold trials that aborted on their stretch"
    code, out, err = cli("replay", folder / "out", "--overrides", "F_abort=1000", "--json")
    assert code == 0, err
    replayed = [json.loads(line) for line in out.splitlines()]
    assert len(replayed) == 12
    changed = {r["id"] for r in replayed if r["replay"]["divergence"] is not None}
    assert changed == {r["id"] for r in aborted}
    for r in replayed:  # a trial that did not abort decided as it did, bit for bit
        if r["id"] not in changed:
            assert r["replay"]["faithful"] and all(v is None for v in r["replay"]["first_difference"].values())
        else:
            assert r["replay"]["divergence"]["recorded_state"].endswith("abort")
    # the table: the same count, per role and pairing
    code, out, err = cli("replay", folder / "out", "--overrides", "F_abort=1000")
    assert code == 0, err
    assert f"{len(aborted)} would have decided differently" in out
    table = {tuple(line.split()[:3]): line.split() for line in out.splitlines() if line.split()[:1] in
             (["hard"], ["soft"], ["follower"])}
    goals = lambda r: "-" if None in (r["robot_goal"], r["human_goal"]) else (  # noqa: E731
        "same" if r["robot_goal"] == r["human_goal"] else "diff")
    assert sum(int(cells[3]) for cells in table.values()) == 12
    for (role, human, pairing), cells in table.items():
        mine = [r for r in rows if r["robot_role"] == role and r["human"] == human and goals(r) == pairing]
        assert int(cells[3]) == len(mine)
        assert int(cells[4]) == sum(1 for r in mine if r["class"] == "abort")
    assert "counterfactual" in out


def test_the_recorded_value_changes_nothing(folder, cli):
    code, out, err = cli("replay", folder / "out", "--overrides", "common.F_abort=32.0")
    assert code == 0, err
    assert "0 would have decided differently" in out


def test_a_folder_needs_a_chart_or_parameters(folder, cli):
    code, _, err = cli("replay", folder / "out")
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "--behaviour CHART" in err


def test_a_chart_that_needs_a_robot_goal_leaves_out_the_trials_without_one(folder, cli):
    rows = _rows(folder)
    goalless = sorted(r["id"] for r in rows if r["robot_goal"] is None)
    assert goalless  # the follower's
    code, out, err = cli("replay", folder / "out", "--behaviour", "hard", "--json")
    assert code == 0, err
    replayed = [json.loads(line) for line in out.splitlines()]
    assert sorted(r["id"] for r in replayed) == sorted(r["id"] for r in rows if r["robot_goal"] is not None)
    # a trial of the hard chart itself decides as it did; another chart's is compared by what the robot did
    for r in replayed:
        if r["robot_role"] == "hard":
            assert r["replay"]["divergence"] is None
    code, out, err = cli("replay", folder / "out", "--behaviour", "hard")
    assert f"left out: {len(goalless)} trials whose robot had no goal of its own ({', '.join(goalless)})" in out
