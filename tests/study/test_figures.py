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


# ---------------------------------------------------------------- what the figures and the report show

import dataclasses  # noqa: E402

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402

from proactive_hri.runtime.study import plots  # noqa: E402
from proactive_hri.runtime.study.report import CLASSES, markdown, summarise_rows  # noqa: E402


def judged_rows(config, rng_classes=("success",)):
    """The planned rows, judged, with time in two tags; listed by role in alphabetical order (as the
    log's rows may come), which is not the order of the study's roles."""
    rows = []
    for i, row in enumerate(planned_rows(config)):
        cls = rng_classes[i % len(rng_classes)]
        rows.append({**row, "class": cls, "success": cls == "success", "reason": "r", "switches": 1,
                     "dwell_s": {"agreement": 0.5 + i % 3, "disagreement": 1.0}, "visits": {"agreement": 1},
                     "tray_goal": row["robot_goal"], "human_mistakes": []})
    return sorted(rows, key=lambda r: r["robot_role"])


def test_the_dwell_panels_are_in_the_reports_order(tmp_path):
    config = load_study_config(SMALL)
    rows = judged_rows(config)
    assert list(dict.fromkeys(r["robot_role"] for r in rows)) == sorted(config.behaviours)  # the rows' own order
    report_order = list(summarise_rows(rows, list(config.behaviours))["roles"])
    assert report_order != sorted(report_order)
    figs = ReportFigures(config, tmp_path, beside=False)
    figs.draw(rows)
    kind, drawn_rows, reference, roles, _ = figs._jobs["dwell.png"]
    assert kind == "dwell" and roles == report_order
    fig = plots.dwell_figure(drawn_rows, reference, roles)
    assert [ax.get_title().split(":")[0] for ax in fig.axes] == report_order


def test_a_tag_has_one_colour_in_every_dwell_panel():
    rows = [{"robot_role": "a", "dwell_s": {"perception": 1.0}},
            {"robot_role": "b", "dwell_s": {"agreement": 1.0, "perception": 2.0}}]
    fig = plots.dwell_figure(rows, roles=["b", "a"])
    colours = [{t.get_text(): h.get_facecolor() for t, h in zip(ax.get_legend().texts, ax.get_legend().legend_handles)}
               for ax in fig.axes]
    assert colours[0]["perception"] == colours[1]["perception"] != colours[0]["agreement"]


def test_a_role_the_report_does_not_name_gets_its_panel_after_the_others():
    rows = [{"robot_role": role, "dwell_s": {"agreement": 1.0}} for role in ("b", "z", "a")]
    assert plots.dwell_roles(rows, ["z", "q"]) == ["z", "b", "a"]  # q has no rows: no panel


def _overlap(a, b) -> bool:
    """Do two display boxes share area (touching edges do not count)?"""
    return min(a.x1, b.x1) - max(a.x0, b.x0) > 0.5 and min(a.y1, b.y1) - max(a.y0, b.y0) > 0.5


shares = st.lists(st.sampled_from(("success", "failure", "abort", "stalemate", "not_judged", "errors")),
                  min_size=1, max_size=6)


@settings(max_examples=12, deadline=None)
@given(roles=st.lists(shares, min_size=1, max_size=5), with_reference=st.booleans())
def test_the_outcome_legend_covers_no_bar(roles, with_reference):
    summary = {"roles": {}}
    for i, kinds in enumerate(roles):
        summary["roles"][f"r{i}"] = {"trials": len(kinds), **{k: kinds.count(k) for k in plots.KINDS}}
    reference = {"label": "ref", "roles": {"r0": {"trials": 4, "success": 4}}} if with_reference else None
    fig = plots.outcomes_figure(summary, reference)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    (ax,) = fig.axes
    legend = ax.get_legend().get_window_extent(renderer)
    bars = [p.get_window_extent(renderer) for p in ax.patches if p.get_height() > 0]
    assert bars and not any(_overlap(legend, bar) for bar in bars)
    assert fig.bbox.contains(legend.x0, legend.y0) and fig.bbox.contains(legend.x1 - 1, legend.y1 - 1)  # not cut off


rows_of_pairings = st.lists(st.fixed_dictionaries({
    "robot_role": st.sampled_from(["hard", "soft"]), "human": st.sampled_from(["none", "soft", "hard"]),
    "robot_goal": st.sampled_from(["g1", "g2", None]), "human_goal": st.sampled_from(["g1", "g3", None]),
    "class": st.sampled_from(CLASSES)}), min_size=1, max_size=12)
SUCCESS_GOALS = {"hard": {"hard": frozenset({"robot"}), "soft": frozenset({"robot", "human"})},
                 "soft": {"hard": frozenset({"human"})}}
REFERENCE = {"label": "their study", "roles": {"hard": {"trials": 9, "success": 7}}}


def report_of(config, rows, reference):
    for i, r in enumerate(rows):
        r.update(id=f"00-{i:03d}", grid=0, error=None, success=r["class"] == "success", reason="r", switches=0,
                 dwell_s={}, visits={}, tray_goal=r["robot_goal"], human_mistakes=[])
    summary = summarise_rows(rows, ["hard", "soft"], SUCCESS_GOALS)
    return summary, markdown(dataclasses.replace(config, reference=reference), [({}, summary)], [])


@pytest.fixture(scope="module")
def small():
    config = load_study_config(SMALL)
    assert not config.reference
    return config


@settings(max_examples=60, deadline=None)
@given(rows=rows_of_pairings, with_reference=st.booleans())
def test_what_bounds_success_is_said_where_a_ceiling_is_and_compared_only_with_a_declared_reference(
        small, rows, with_reference):
    config = small
    summary, text = report_of(config, rows, REFERENCE if with_reference else {})
    bounded = any(g["ceiling"] is not None for o in summary["roles"].values() for g in o["pairings"])
    assert ("Success at most:" in text) == bounded
    assert ("The study config decides" in text) == (bounded and with_reference)
    assert ("their study" in text) == with_reference
    assert "paper" not in text  # this study has nothing to do with the paper


def test_a_sweeps_table_has_a_column_for_every_class_of_every_role():
    config = load_study_config(SMALL)
    rows = judged_rows(config, ("success", "failure", "failure", "abort", "stalemate"))
    points = [({"common.F_C": 16}, summarise_rows(rows, list(config.behaviours))),
              ({"common.F_C": 20}, summarise_rows(rows[:5], list(config.behaviours)))]
    text = markdown(config, points, [])
    table = text.split("## Sweep\n\n", 1)[1].split("\n\n", 1)[0].splitlines()
    head = [c.strip() for c in table[0].strip("|").split("|")]
    assert head == ["point", *(f"{role} {kind}" for role in config.behaviours for kind in CLASSES), "errors"]
    for line, (_, s) in zip(table[2:], points):
        cells = dict(zip(head, (c.strip() for c in line.strip("|").split("|"))))
        for role in config.behaviours:
            o = s["roles"][role]
            assert cells[f"{role} failure"].split(" ")[0] == str(o["failure"])
    assert any(s["roles"][r]["failure"] for _, s in points for r in config.behaviours)
