"""The estimate records only the recorder columns its properties read.

`signals.ROW_COLUMNS` says which columns each per-period signal is made from. Two things must hold:
every signal is the same array when only its columns (and the trace's own, `t` and `state`) are
recorded, the others NaN; and the lock-step engine recording only some columns (no intent among
them, so it recognises only the readings an HLC tick reads) runs the very same trials: the same
ends and, in the columns it keeps, the same rows bit for bit.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from proactive_hri.runtime.control.recorder import COLUMNS, Recorder
from proactive_hri.runtime.trial import run_trials
from proactive_hri.runtime.verify.scenario import human_values
from proactive_hri.runtime.verify.signals import ROW_COLUMNS, ROW_SIGNALS, TRACE_COLUMNS, Trace, columns_read

from .drawn import drawn_configs

SPACE = """\
behaviour: {chart}
given:
  robot_goal: [g1, g2, g3]
  partner:
    commitment: [hard, soft, none]
    goal: [g1, g2, g3, same]
    subject: [typical, 0, 1, 2]
    parameters: {{force_limit_max: [18, 40]}}
  overrides: {{F_abort: [20, 36]}}
  duration: {{one_of: [1.5, 3]}}
properties:
  ends:
    at_end: final
"""
TRIALS = 16  # more than the engine's tail (lockstep.TAIL), so some rows are the engine's and some the scalar loop's


@pytest.fixture(scope="module")
def trials(tmp_path_factory):
    folder = tmp_path_factory.mktemp("columns")
    pf, scenarios, configs = drawn_configs(folder, "space.props.yaml", SPACE, 4, TRIALS)
    return pf, folder, scenarios, configs, run_trials(configs, narrowest=2)


def test_every_row_signal_says_its_columns():
    assert set(ROW_COLUMNS) == {d.name for d in ROW_SIGNALS}
    assert all(set(c) <= set(COLUMNS) for c in ROW_COLUMNS.values())
    assert columns_read(["stretch", "tick", "F_act", "stretch"]) == (*TRACE_COLUMNS, "Fstr_x", "Fstr_y", "Fact_x",
                                                                       "Fact_y")


def _only(result, keep: tuple):
    """The result as if only `keep` had been recorded: the other columns NaN."""
    rec = Recorder(result.recorder.every)
    rec.states = list(result.recorder.states)
    data = result.recorder.data.copy()
    data[:, [i for i, c in enumerate(COLUMNS) if c not in keep]] = np.nan
    rec.add_block(data)
    return dataclasses.replace(result, recorder=rec)


def test_each_signal_is_made_from_its_columns_alone(trials):
    pf, folder, scenarios, _, results = trials
    for result, scenario in zip(results, scenarios):
        human = human_values(scenario.partner, folder)
        full = Trace(result, pf.shape, human)
        for name in ROW_COLUMNS:
            narrow = Trace(_only(result, columns_read([name])), pf.shape, human)
            np.testing.assert_array_equal(narrow.arrays[name], full.arrays[name], err_msg=name)


def test_the_engine_recording_a_few_columns_runs_the_same_trials(trials):
    _, _, _, configs, full = trials
    for keep in (TRACE_COLUMNS, columns_read(["stretch", "F_act", "cmd_vx"]), columns_read(["intent", "speed"])):
        few = run_trials(configs, narrowest=2, columns=keep)
        for a, b in zip(full, few):
            assert (a.outcome, a.end, a.goal_reached_index, a.trace) == (b.outcome, b.end, b.goal_reached_index, b.trace)
            assert a.recorder.states == b.recorder.states
            kept = [COLUMNS.index(c) for c in keep]
            np.testing.assert_array_equal(a.recorder.data[:, kept], b.recorder.data[:, kept])
        dropped = [i for i, c in enumerate(COLUMNS) if c not in keep]
        assert any(np.isnan(b.recorder.data[:, dropped]).all() for b in few)  # some trials' rows are all the engine's
