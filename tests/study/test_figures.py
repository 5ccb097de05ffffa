"""The report's figures: which examples are known before any row, and the side process that draws them."""

import os
from pathlib import Path

import pytest

from proactive_hri.runtime.study.config import load_study_config
from proactive_hri.runtime.study.executors import SideProcess
from proactive_hri.runtime.study.figures import expected_examples, pick_examples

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


def test_a_side_process_with_jobs_running_is_stopped_by_close():
    import time

    side = SideProcess()
    side.start()
    side.submit("slow", time.sleep, 60)
    side.close()  # its result never asked for: terminated, not waited for
    assert not side._process.is_alive()
