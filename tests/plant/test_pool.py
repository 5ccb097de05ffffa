"""Blocks by slot: a row leaving frees its slot for the next, and the pool grows as it must."""

import numpy as np

from proactive_hri.plant.pool import BlockPool


def test_slots_are_distinct_reused_and_keep_their_blocks():
    pool = BlockPool((4,))
    first = pool.take(3)
    assert sorted(first.tolist()) == [0, 1, 2] and len(pool.blocks) >= 3
    pool.blocks[first] = np.arange(12.0).reshape(3, 4)
    more = pool.take(5)  # grows
    assert len(set(first.tolist()) | set(more.tolist())) == 8 and len(pool.blocks) >= 8
    assert pool.blocks[first].tolist() == np.arange(12.0).reshape(3, 4).tolist()  # growing moved no block
    pool.give(first[1:2])
    again = pool.take(1)
    assert again.tolist() == first[1:2].tolist()  # the freed slot, not a new one
    assert pool.take(0).tolist() == []
