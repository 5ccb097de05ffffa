"""The recorder holds the same rows whether they came as tuples (the scalar loop) or as an array
(the lock-step engine), and in the order they came."""

from __future__ import annotations

import numpy as np
import pytest

from proactive_hri.runtime.config import load_trial_config
from proactive_hri.runtime.control.lane_rows import CHUNK, LaneRows
from proactive_hri.runtime.control.recorder import COLUMNS, Recorder
from proactive_hri.runtime.paths import specs_dir
from proactive_hri.runtime.trial import build


def _row(i: int) -> tuple:
    return (i * 0.002, *(0.1 * i + j for j in range(len(COLUMNS) - 3)), i % 3 - 1, i % 2)


def test_a_block_then_appended_rows_read_as_the_tuples_alone():
    rows = [_row(i) for i in range(10)]
    alone = Recorder()
    alone.rows.extend(rows)
    both = Recorder()
    both.add_block(np.array(rows[:6], dtype=float))
    assert len(both) == 6 and both.data.shape == (6, len(COLUMNS))
    both.rows.extend(rows[6:])  # the scalar loop, resuming a trial the engine began
    assert len(both) == 10
    assert repr(both.rows) == repr(alone.rows)  # intent and state come back as ints
    assert np.array_equal(both.data, alone.data)


def test_lane_rows_keep_each_trial_in_order_across_blocks():
    log = LaneRows()
    slots = log.join(3)
    fill = np.zeros(3, dtype=np.int64)
    n = CHUNK * 2 + 5
    for k in range(n):
        values = np.array([[k, lane] + [0.0] * (len(COLUMNS) - 2) for lane in range(3)], dtype=float)
        fill = log.write([0, 1, 2], slots, fill, values)
    for lane in range(3):
        rows = log.take(lane, int(slots[lane]), int(fill[lane]))
        assert rows[:, 0].tolist() == list(range(n)) and set(rows[:, 1]) == {lane}
    assert sorted(log.pool.free) == sorted(slots.tolist())  # every slot given back


def _recorded_trial(name="soft_vs_soft_diff.yaml", fault_at=None):
    """A shipped trial run recorded by the scalar loop; with `fault_at`, its plant raises at that read."""
    config = load_trial_config(specs_dir() / "trials" / name)
    spec, layout, robot_goal, plant, loop = build(config)
    loop.recorder = Recorder()
    if fault_at is not None:
        read, calls = plant.read, [0]

        def failing_read():
            calls[0] += 1
            if calls[0] > fault_at:
                raise ConnectionError("the link dropped")
            return read()

        plant.read = failing_read
        with pytest.raises(ConnectionError):
            loop.run(config.duration)
    else:
        loop.run(config.duration)
    plant.close()
    return loop.recorder


def test_a_fault_mid_trial_keeps_the_periods_before_it():
    rec = _recorded_trial(fault_at=300)
    assert len(rec) == 300 and len(rec.extras) == 300
    assert rec.column("t")[-1] == pytest.approx(299 * 0.002)
