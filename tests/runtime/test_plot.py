"""The trial plot: the active state and the recognised intent on rows of their own, and one time
base (seconds from the grasp) for its title, its axes and the trial's JSON."""

from __future__ import annotations

import re
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from proactive_hri.runtime.config import load_trial_config
from proactive_hri.runtime.paths import specs_dir
from proactive_hri.runtime.plot import plot_trial, trial_figure
from proactive_hri.runtime.trial import run_trial


def labels(ax) -> list[str]:
    return [t.get_text() for t in ax.get_yticklabels()]


def state_and_intent_axes(fig, states, goals):
    (state_ax,) = [ax for ax in fig.axes if labels(ax) == list(states)]
    (intent_ax,) = [ax for ax in fig.axes if labels(ax) == ["idle", *goals]]
    return state_ax, intent_ax


def title_seconds(fig) -> float:
    return float(re.search(r"\(([-0-9.]+) s from the grasp\)", fig._suptitle.get_text()).group(1))


def check_figure(fig, rec, grasp, goals):
    state_ax, intent_ax = state_and_intent_axes(fig, rec.states, goals)
    assert state_ax is not intent_ax
    a, b = state_ax.get_position(), intent_ax.get_position()
    assert a.y0 >= b.y1 or b.y0 >= a.y1  # rows of their own: the axes do not share a band of the page
    (state_line,) = state_ax.get_lines()[:1]
    intent_line = intent_ax.get_lines()[0]
    assert np.array_equal(state_line.get_ydata(), rec.column("state"))
    assert np.array_equal(intent_line.get_ydata(), rec.column("intent"))
    t = rec.column("t") - grasp
    for line in (state_line, intent_line):
        assert np.array_equal(line.get_xdata(), t)
    assert title_seconds(fig) == pytest.approx(t[-1], abs=0.005)
    return state_line


@pytest.fixture(scope="module")
def trial():
    return run_trial(load_trial_config(specs_dir() / "trials" / "soft_vs_soft_diff.yaml"), record=True)


def test_a_trials_plot_and_its_json_share_one_time_base(trial, tmp_path):
    summary = trial.summary()
    fig = trial_figure(trial)
    state_line = check_figure(fig, trial.recorder, summary["grasp_s"], [f"g{i + 1}" for i in range(3)])
    assert title_seconds(fig) == pytest.approx(summary["duration_s"], abs=0.005)
    x, y = state_line.get_xdata(), state_line.get_ydata()
    changes = x[1:][np.diff(y) != 0]
    period = np.diff(trial.recorder.column("t")).max()  # a transition is recorded in the row of its period
    for t_json, _, _ in summary["transitions"]:
        assert np.min(np.abs(changes - t_json)) <= period + 1e-9, t_json
    plot_trial(trial, tmp_path / "t.png")
    assert (tmp_path / "t.png").read_bytes().startswith(b"\x89PNG")


def test_a_mark_on_the_loops_clock_is_drawn_where_the_axis_puts_that_moment(trial):
    when = 1.5  # s on the loop's clock, as a property's violation is timed
    fig = trial_figure(trial, marks=[(when, "here")])
    state_ax, _ = state_and_intent_axes(fig, trial.recorder.states, ["g1", "g2", "g3"])
    marked = [line.get_xdata()[0] for line in state_ax.get_lines() if line.get_label() == "here"]
    assert marked == [pytest.approx(when - trial.summary()["grasp_s"])]


class Recording:
    """A stand-in recorder: columns by name, state names."""

    def __init__(self, columns: dict, states: list[str]):
        self.columns, self.states = columns, states

    def column(self, name):
        return self.columns[name]


@settings(max_examples=8, deadline=None)
@given(n_states=st.integers(1, 12), n_goals=st.integers(1, 5), n=st.integers(2, 60),
       grasp=st.none() | st.floats(0, 2), data=st.data())
def test_any_recording_keeps_states_and_intent_apart_on_one_time_axis(n_states, n_goals, n, grasp, data):
    states = [f"s{i}" if i % 2 else f"g{i + 1}" for i in range(n_states)]  # state names that look like goals too
    t = np.arange(n) * 0.002
    columns = {name: np.zeros(n) for name in ("x", "y", "yaw", "FH_x", "FH_y", "FR_x", "FR_y", "Fstr_x", "Fstr_y",
                                              "Fref_x", "Fref_y", "Fact_x", "Fact_y")}
    columns["t"] = t
    columns["state"] = np.array(data.draw(st.lists(st.integers(0, n_states - 1), min_size=n, max_size=n)), float)
    columns["intent"] = np.array(data.draw(st.lists(st.integers(-1, n_goals - 1), min_size=n, max_size=n)), float)
    layout = SimpleNamespace(positions=[(0.5, 0.1 * i) for i in range(n_goals)], site_radius=0.05)
    result = SimpleNamespace(name="x", behaviour="b", outcome="o", recorder=Recording(columns, states), layout=layout,
                             robot_goal_index=0, end=SimpleNamespace(grasp_t=grasp))
    fig = trial_figure(result)
    check_figure(fig, result.recorder, grasp or 0.0, [f"g{i + 1}" for i in range(n_goals)])


def test_no_legend_covers_the_names_of_the_grasp_and_a_mark(trial):
    """The grasp's line is drawn at the left of the pose axes, where their legend sits: its name and a
    mark's go above the axes, clear of every legend."""
    fig = trial_figure(trial, marks=[(trial.summary()["grasp_s"] + 0.1, "violation")])
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    names = [t for ax in fig.axes for t in ax.texts if t.get_text() in ("grasp", "violation")]
    assert sorted(t.get_text() for t in names) == ["grasp", "violation"]
    legends = [ax.get_legend().get_window_extent(renderer) for ax in fig.axes if ax.get_legend() is not None]
    assert legends
    for name in names:
        box = name.get_window_extent(renderer)
        assert not any(box.overlaps(legend) for legend in legends), name.get_text()
