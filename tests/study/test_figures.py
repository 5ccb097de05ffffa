"""The report's figures: which examples are known before any row, and the side process that draws them."""

import json
import os
from pathlib import Path

import pytest

from proactive_hri.runtime.study import figures
from proactive_hri.runtime.study.config import load_study_config
from proactive_hri.runtime.study.executors import SideProcess, SideProcessError
from proactive_hri.runtime.study.figures import ReportFigures, example_name, expected_examples, pick_examples
from proactive_hri.runtime.study.log import seal
from proactive_hri.runtime.study.report import plain

HERE = Path(__file__).parent
SMALL = HERE / "small.yaml"


def planned_rows(config):
    return [{**task.to_dict(), "error": None} for task in config.tasks()]


def test_the_examples_expected_before_any_row_are_the_ones_picked_without_errors():
    config = load_study_config(SMALL)
    assert not config.examples  # the default picks: each role's first trial with two goals that differ
    rows = planned_rows(config)
    picked = {r["id"] for r in pick_examples(config, rows)}
    assert picked and expected_examples(config) == picked


def test_an_expected_example_that_ends_in_an_error_is_not_picked():
    config = load_study_config(SMALL)
    rows = planned_rows(config)
    first = next(r for r in rows if r["id"] in expected_examples(config))
    first["error"] = "RuntimeError: boom"
    assert first["id"] not in {r["id"] for r in pick_examples(config, rows)}


def _pid() -> int:
    return os.getpid()


def _fail(message: str) -> None:
    raise ValueError(message)


def test_a_side_process_runs_jobs_away_from_here_and_returns_their_results_by_key():
    side = SideProcess()
    side.start()
    try:
        side.submit("a", _pid)
        side.submit("b", _fail, "no figure")
        side.submit("c", _pid)
        assert side.result("c") != os.getpid() and side.result("a") != os.getpid()
        with pytest.raises(ValueError, match="no figure"):
            side.result("b")
    finally:
        side.close()
    assert not side._process.is_alive()


def test_a_job_that_dies_without_its_result_is_an_error_not_a_wait():
    side = SideProcess()
    side.start()
    try:
        side.submit("dies", os._exit, 3)
        side.submit("lives", _pid)
        with pytest.raises(SideProcessError, match="died"):
            side.result("dies")
        assert side.result("lives") != os.getpid()
    finally:
        side.close()


def test_a_side_process_with_jobs_running_is_stopped_by_close():
    import time

    side = SideProcess()
    side.start()
    side.submit("slow", time.sleep, 60)
    side.close()  # its result never asked for: terminated, not waited for
    assert not side._process.is_alive()


def _row_as_png(kind: str, *args) -> bytes:
    """A stand-in for drawing: the figure's "picture" is the row it was drawn from."""
    return json.dumps(args[-1] if kind == "example" else kind, sort_keys=True).encode()


def test_an_example_drawn_early_is_drawn_again_from_the_logged_row_when_they_differ(tmp_path, monkeypatch):
    monkeypatch.setattr(figures, "draw_figure", _row_as_png)
    config = load_study_config(SMALL)
    logged = [plain(seal({**row, "tray_goal": "g1"})) for row in planned_rows(config)]
    pick = pick_examples(config, logged)[0]
    report = ReportFigures(config, tmp_path, beside=True)
    report.start()
    try:
        report.written({**pick, "tray_goal": "g2"})  # as it came from the worker, unlike what the log holds
        report.worker_free()
        report.draw(logged)
        paths = report.write()
    finally:
        report.close()
    assert str(tmp_path / example_name(pick)) in paths
    assert json.loads((tmp_path / example_name(pick)).read_bytes()) == pick
