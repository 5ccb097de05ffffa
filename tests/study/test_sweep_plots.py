"""A sweep's figures say which point they show (its first: the parameter and value in the title); a
study without a sweep's say nothing of one."""

from pathlib import Path

import pytest

from proactive_hri.runtime.config import trial_config_from
from proactive_hri.runtime.study import plots
from proactive_hri.runtime.study.config import load_study_config
from proactive_hri.runtime.study.figures import ReportFigures, pick_examples
from proactive_hri.runtime.trial import run_trial

SMALL = Path(__file__).with_name("small.yaml")
SWEEP = "sweep:\n  hard.agree_hold: [0.4, 0.6]\n"
POINT = "sweep point hard.agree_hold = 0.4"


def study(tmp_path, sweep: bool):
    path = tmp_path / "small.yaml"
    path.write_text(SMALL.read_text() + (SWEEP if sweep else ""))
    return load_study_config(path)


def rows_of(config):
    rows = []
    for task in config.tasks():
        row = task.to_dict()
        rows.append({**row, "error": None, "class": "success", "success": True, "reason": "r", "switches": 1,
                     "dwell_s": {"agreement": 1.0}, "visits": {"agreement": 1}, "tray_goal": row["robot_goal"],
                     "human_mistakes": []})
    return rows


def titles(fig) -> str:
    said = [ax.get_title() for ax in fig.axes] + [fig._suptitle.get_text() if fig._suptitle else ""]
    return "\n".join(said)


@pytest.mark.parametrize("sweep", [True, False], ids=["sweep", "no sweep"])
def test_the_outcome_and_dwell_figures_name_the_sweep_point_they_show(tmp_path, sweep):
    config = study(tmp_path, sweep)
    assert len(config.grid()) == (2 if sweep else 1)
    figs = ReportFigures(config, tmp_path, beside=False)
    figs.draw(rows_of(config), examples=False)
    kind, summary, reference, point = figs._jobs["outcomes.png"]
    outcomes = plots.outcomes_figure(summary, reference, point)
    kind, rows, reference, roles, point = figs._jobs["dwell.png"]
    dwell = plots.dwell_figure(rows, reference, roles, point)
    assert all(r["grid"] == 0 for r in rows)  # what they draw is the first point's
    for fig in (outcomes, dwell):
        assert (POINT in titles(fig)) == sweep and ("sweep" in titles(fig)) == sweep, titles(fig)


def test_the_splits_figure_names_its_point():
    analysis = {"role": "hard", "curve": [{"hard": h, "success": 10 - h, "abort": h} for h in range(4)], "low": 0,
                "high": 2, "reference_success": 8, "reference_abort": None, "declared_hard": 1, "undetermined": 3}
    fig = plots.splits_figure([analysis], "ref", POINT)
    assert POINT in titles(fig) and "sweep" not in titles(plots.splits_figure([analysis], "ref"))


def test_an_example_figure_names_the_sweep_point_of_its_trial(tmp_path):
    config = study(tmp_path, sweep=True)
    row = {**pick_examples(config, rows_of(config))[0], "tray_goal": "g1"}
    assert row["sweep"] == {"hard.agree_hold": 0.4}
    result = run_trial(trial_config_from(config.trial_raw(config.task_by_id(row["id"])), config.path), record=True)
    assert POINT in titles(plots.example_figure(result, row))
    assert "sweep" not in titles(plots.example_figure(result, {**row, "sweep": {}}))
