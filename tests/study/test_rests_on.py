"""What a report rests on, its distributions and its split analysis: from configs and rows alone, no trial run."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import assume, given, settings, strategies as st

from proactive_hri.runtime.config import ConfigError
from proactive_hri.runtime.study import rests_on, splits
from proactive_hri.runtime.study.config import load_study_config, parse_study_config
from proactive_hri.runtime.study.report import distributions

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "specs" / "studies" / "paper.yaml"


def test_the_paper_study_lists_its_assumptions_as_run():
    text = PAPER.read_text().replace("overrides: {}", "overrides: {hard.agree_hold: 0.7}")
    config = parse_study_config(text, PAPER)
    found = rests_on.study_assumptions(config)
    items = {(a["in"].split(" ")[0], a["item"]): a["value"] for a in found}
    assert items[("hard", "agree_hold")] == "0.7"  # the override, as run
    assert items[("soft", "agree_hold")] != "0.7"  # hard's override reaches hard only
    assert ("study", "different_goals") in items and ("study", "roles[2]") in items  # the config's own
    assert ("study", "roles[0]") not in items  # the follower's split is the paper's, not an assumption
    assert ("population", "onset_delay") in items
    assert all(a["source"] for a in found)


def test_a_source_of_nothing_is_refused_with_its_place(tmp_path):
    bad = PAPER.read_text().replace("  trial.limits.duration:", "  trial.limits.durration:")
    path = tmp_path / "bad.yaml"
    path.write_text(bad)
    with pytest.raises(ConfigError, match="sources.trial.limits.durration: this file has no value"):
        load_study_config(path)
    done = subprocess.run([sys.executable, "-m", "proactive_hri", "check", str(path)], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "Traceback" not in done.stderr + done.stdout
    assert f"{path}:" in done.stdout + done.stderr


def test_check_sources_lists_a_study_configs_own_numbers(tmp_path):
    done = subprocess.run([sys.executable, "-m", "proactive_hri", "check", "--sources", str(PAPER)], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0] == f"{PAPER} (study)"
    assert any(line.startswith("roles[0]") and "paper" in line and "9 Hard, 11 Soft" in line for line in lines)
    assert any(line.startswith("roles[4]") and "hard vs hard: 30 trials" in line and "assumption" in line for line in lines)
    assert any(line.startswith("trial.limits.duration") and "30.0" in line for line in lines)


@settings(max_examples=25, deadline=None)
@given(st.from_regex(r"[a-z_]{1,12}(\.[a-z_]{1,12}){0,3}", fullmatch=True))
def test_any_key_of_sources_naming_no_value_is_one_located_error(key):
    text = PAPER.read_text()
    config = parse_study_config(text, PAPER)
    assume(rests_on.value_at(config.raw, key) is None)
    bad = text.replace("sources:                        # where the config's other numbers come from\n",
                       f"sources:\n  {key}: {{assumption: why}}\n", 1)
    with pytest.raises(ConfigError) as caught:
        parse_study_config(bad, PAPER)
    assert str(caught.value).splitlines()[0].startswith(f"{PAPER}:") and f"sources.{key}" in str(caught.value)


def _row(switches: int, agreement: float, visits: int, final: str, outcome: str) -> dict:
    return {"switches": switches, "dwell_s": {"agreement": agreement, "disagreement": 0.0},
            "visits": {"agreement": visits, "disagreement": 0}, "final_state": final, "outcome": outcome}


def test_distributions_count_switches_episodes_and_ends():
    rows = [_row(0, 1.0, 1, "on_goal_site", "on_goal_site"), _row(1, 2.0, 2, "commit.nominal", "nominal"),
            _row(2, 3.0, 1, "abort", "abort"), _row(3, 0.0, 0, "on_goal_site", "on_goal_site"),
            _row(7, 4.0, 1, "commit.forced", "forced")]
    d = distributions(rows, ["agreement", "disagreement"], {"commit"})
    assert d["switches"] == {"0": 1, "1": 1, "2": 1, "3+": 2}
    assert d["episode_quartiles_s"]["agreement"] == [1.0, 2.0, 3.25]  # episodes 1, 1, 3, 4: a trial's mean episode
    assert d["episode_quartiles_s"]["disagreement"] is None
    assert d["reached_commit"] == 2 and d["on_site_negotiating"] == 2


class _Config:
    """What splits reads of a study config: the raw roles (located), goals' odds, the reference."""

    def __init__(self, text: str):
        from proactive_hri.config.source import parse_yaml

        self.raw = parse_yaml(text, "x.yaml")
        self.different_goals = 2 / 3
        self.reference = {"roles": {"hard": {"trials": 90, "success": 78, "abort": 8}}}


SPLIT = """roles:
  - {robot: hard, human: none, trials: 30, source: {assumption: even}}
  - {robot: hard, human: soft, trials: 30, source: {assumption: even}}
  - {robot: hard, human: hard, trials: 30, source: {assumption: even}}
"""


def _summary(rates: dict) -> dict:
    pairings = [{"human": h, "goals": "different goals", "trials": 30, "success": s, "abort": a,
                 "ceiling": 0 if h == "hard" else None} for h, (s, a) in rates.items()]
    return {"roles": {"hard": {"pairings": pairings}}}


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 30), st.integers(0, 30), st.integers(0, 30))
def test_the_rows_over_the_split_reweight_the_rates_linearly(none, soft, hard):
    a = splits.role_split(_Config(SPLIT), _summary({"none": (none, 0), "soft": (soft, 0), "hard": (hard, 0)}), "hard")
    for row in a["curve"]:
        h = row["hard"]
        expected = h * hard / 30 + (90 - h) / 2 * (none + soft) / 30
        assert row["success"] == pytest.approx(expected, abs=0.051)
    assert a["curve"][30]["success"] == pytest.approx(none + soft + hard, abs=0.051)  # the study's own split


def test_the_range_the_reference_allows_is_its_non_successes_over_the_odds_of_differing():
    a = splits.role_split(_Config(SPLIT), _summary({"none": (30, 0), "soft": (24, 4), "hard": (8, 15)}), "hard")
    assert (a["low"], a["high"]) == (0, 18)  # (90 - 78) / (2/3)
    assert "90 - 78 = 12" in a["arithmetic"][0]
