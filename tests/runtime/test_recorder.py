"""The recorder holds the same rows whether they came as tuples (the scalar loop) or as an array
(the lock-step engine), and in the order they came."""

from __future__ import annotations

import numpy as np

from proactive_hri.runtime.control.lane_rows import CHUNK, LaneRows
from proactive_hri.runtime.control.recorder import COLUMNS, Recorder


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
