"""The human-human baseline: deterministic rows, and figures a human-human study would read."""

from __future__ import annotations

from pathlib import Path

import pytest

from proactive_hri.runtime.baseline import load_baseline_config, markdown, run_baseline, table
from proactive_hri.runtime.baseline.runner import measure
from proactive_hri.runtime.cli.main import main
from proactive_hri.plant.dyad import DyadRun
from proactive_hri.config.source import SourceError

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ROOT / "specs" / "baseline" / "hh.yaml"


def small(tmp_path, trials=2, **changes) -> Path:
    text = SHIPPED.read_text().replace("population: population ", f"population: {ROOT / 'specs/humans/population.yaml'} ")
    text = text.replace("trials: 12 ", f"trials: {trials} ")
    for old, new in changes.items():
        text = text.replace(old, new)
    path = tmp_path / "hh.yaml"
    path.write_text(text)
    return path


def test_same_seed_same_rows_other_seed_other_rows(tmp_path):
    config = load_baseline_config(small(tmp_path))
    first, again = run_baseline(config), run_baseline(config)
    assert first == again
    other = load_baseline_config(small(tmp_path, **{"seed: 2024": "seed: 7"}))
    assert run_baseline(other) != first
    assert len(first) == 2 * len(config.pairings)
    for row in first:
        assert row["subject_a"] != row["subject_b"]
        if row["goals"] == "same":
            assert row["goal_a"] == row["goal_b"]
        elif row["goals"] == "different":
            assert row["goal_a"] != row["goal_b"]


def test_a_committed_partner_with_a_follower_prevails(tmp_path):
    config = load_baseline_config(small(tmp_path, trials=3))
    rows = [r for r in run_baseline(config) if r["b"] == "none" and r["a"] == "hard"]
    assert rows and all(r["prevailed"] == "a" for r in rows)
    assert all(r["duration_s"] is not None and r["decision_s"] is not None for r in rows)
    text = markdown(config, rows, None)
    assert "human-human" in text and "10.3" in table(config, rows)


def test_decision_and_conflicts_from_headings():
    run = DyadRun(start_t=0.5, end_t=9.5, goal_reached=2,
                  headings=[(0.5, None, None), (1.0, 0, 2), (4.0, "follow", 2), (6.0, 2, 2)])
    m = measure(run)
    assert m == {"duration_s": 9.0, "decision_s": 3.5, "conflicts_s": [3.0]}


def test_a_bad_config_is_one_located_line(tmp_path):
    with pytest.raises(SourceError) as err:
        load_baseline_config(small(tmp_path, **{"{a: hard, b: none}": "{a: hard, b: nobody}"}))
    assert "hh.yaml:23:15: pairings[3].b: needs one of hard, soft, none" in str(err.value)


def test_the_command_prints_the_table_and_writes_the_report(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["baseline", str(small(tmp_path, trials=1)), "--out", str(out)]) == 0
    assert "| hard vs hard, different goals |" in capsys.readouterr().out
    assert (out / "report.md").read_text().count("![baseline](baseline.png)") == 1
    assert (out / "baseline.png").stat().st_size > 0


def test_the_shipped_baseline_s_median_duration_is_inside_the_human_human_range():
    """The calibration the population is held to: the simulated dyads' median trial duration
    within the authors' human-human range (facts read from the config, not pinned here)."""
    import statistics

    config = load_baseline_config(SHIPPED)
    rows = run_baseline(config)
    fact = config.facts["duration_s"]
    durations = [r["duration_s"] for r in rows if r["duration_s"] is not None]
    assert fact["low"] <= statistics.median(durations) <= fact["high"]
