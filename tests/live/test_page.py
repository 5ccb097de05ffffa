"""The live page in a real browser (headless Chromium): a simulated trial watched as it runs, a
recording scrubbed through, each from `proactive` run in a folder outside the checkout."""

from __future__ import annotations

import json

import pytest

from proactive_hri.runtime.recording import read_recording

from .conftest import TRIALS, proactive, url_from

pytestmark = pytest.mark.slow

TRIAL = TRIALS / "soft_vs_soft_diff.yaml"  # four transitions through two compounds, then a goal site


def _recorded_states(path) -> list[str]:
    return [m["state"] for m in read_recording(path).messages("/hlc/state")]


def _leaf_titles(page) -> list[str]:
    """The SVG ids of the chart's states drawn as the active leaf."""
    return page.evaluate("[...document.querySelectorAll('#chart g.leaf > title')].map(t => t.textContent)")


def test_the_live_page_follows_a_simulated_trial(page, tmp_path, artifacts):
    run = proactive("run", TRIAL, "--live", "127.0.0.1:0", "--pace", "0.5", "--record", "trial.mcap", "--json",
                    cwd=tmp_path)
    try:
        url = url_from(run.stderr)
        page.goto(url)
        page.wait_for_function("window.proactive.scene !== null && window.proactive.frames.length > 0")
        first = int(page.get_attribute("#traces", "data-points"))
        page.wait_for_function(f"Number(document.querySelector('#traces').dataset.points) > {first}")  # it grows
        during = page.evaluate("window.proactive.outcome")
        page.wait_for_selector("#outcome[data-ended='1']", timeout=90_000)
        page.screenshot(path=str(artifacts / "live-trial.png"), full_page=True)
        out, err = run.communicate(timeout=60)
    finally:
        if run.poll() is None:
            run.kill()
    assert run.returncode == 0, err
    summary = json.loads(out)
    assert during is None, "the outcome showed before the trial ended"
    # Every state the trial recorded was highlighted, in the recorded order, and the last is drawn so.
    assert page.evaluate("window.proactive.shown") == _recorded_states(tmp_path / "trial.mcap")
    scene = page.evaluate("window.proactive.scene")
    if scene["svg"] is not None:  # (without Graphviz the page names the state only)
        assert _leaf_titles(page) == [scene["states"][summary["final_state"]]]
    assert summary["outcome"] in page.inner_text("#outcome")
    assert f"{summary['duration_s']:.2f} s" in page.inner_text("#outcome")
    # Each transition listed with its time and the guard of the arrow the chart took.
    listed = page.inner_text("#transitions")
    for t, _, target in summary["transitions"][-3:]:
        assert f"{t + summary['grasp_s']:.2f} s" in listed and target in listed
    assert "when " in listed
    assert int(page.get_attribute("#traces", "data-points")) > first
    assert page.elsewhere == [] and page.errors == []  # no external assets, no script error
    assert page.is_hidden("#stop")  # a simulated trial has no Stop button


def test_a_recording_plays_pauses_seeks_and_changes_speed(page, tmp_path, artifacts):
    done = proactive("run", TRIAL, "--record", "trial.mcap", cwd=tmp_path)
    assert done.wait(120) == 0, done.stderr.read()
    states = _recorded_states(tmp_path / "trial.mcap")
    view = proactive("view", "trial.mcap", "--port", "0", cwd=tmp_path)
    try:
        page.goto(url_from(view.stdout, "viewing trial.mcap at "))
        page.wait_for_function("window.proactive.frames.length > 0")
        assert page.is_visible("#player")
        end = page.evaluate("window.proactive.frames[window.proactive.frames.length - 1][0]")
        # seek half way: the page shows that moment's state and no outcome yet
        page.eval_on_selector("#seek", "e => { e.value = 500; e.dispatchEvent(new Event('input')); }")
        now = page.evaluate("window.proactive.now")
        assert now == pytest.approx(end / 2, abs=0.01)
        rec = read_recording(tmp_path / "trial.mcap")
        changes = list(zip(rec.log_times["/hlc/state"] / 1e9, (m["state"] for m in rec.messages("/hlc/state"))))
        expected = [s for t, s in changes if t <= now + 1e-9][-1]
        assert page.get_attribute("#state", "data-state") == expected
        assert page.get_attribute("#outcome", "data-ended") == "0"
        # pause holds the time; play at 8x runs on to the end, through every recorded state
        page.eval_on_selector("#seek", "e => { e.value = 0; e.dispatchEvent(new Event('input')); }")
        page.evaluate("window.proactive.shown = [document.querySelector('#state').dataset.state]")
        page.click("#play")
        page.wait_for_function("window.proactive.now > 0.1")
        page.click("#play")  # pause
        held = page.evaluate("window.proactive.now")
        assert 0.1 < held < end
        page.wait_for_timeout(300)
        assert page.evaluate("window.proactive.now") == held
        page.select_option("#speed", "8")
        assert page.evaluate("window.proactive.speed") == 8
        page.click("#play")
        page.wait_for_selector("#outcome[data-ended='1']", timeout=60_000)
        page.screenshot(path=str(artifacts / "recording.png"), full_page=True)
        assert page.evaluate("window.proactive.shown") == states
        outcome = json.loads(rec.metadata["outcome"]["summary"])
        assert outcome["outcome"] in page.inner_text("#outcome")
        assert "population population, subject 1" in page.inner_text("#config")
        assert page.elsewhere == [] and page.errors == []
    finally:
        view.terminate()
        view.wait(10)
