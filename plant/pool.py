"""Fixed-size blocks for the rows of a batch, that outlast the rows.

A batch's rows come and go as trials join and end; a row that owns a large block (a stream of
pre-drawn random numbers) keeps it in a pool by slot, so that a row leaving frees its slot for the
next to join instead of the whole array being copied to close the gap.
"""

from __future__ import annotations

import numpy as np


class BlockPool:
    def __init__(self, shape: tuple[int, ...]):
        self.blocks = np.empty((0, *shape))
        self.free: list[int] = []

    def take(self, n: int) -> np.ndarray:
        """Slots for `n` new rows (the pool doubles when it runs out)."""
        if len(self.free) < n:
            size = len(self.blocks)
            grown = max(n - len(self.free), size, 1)
            self.blocks = np.concatenate([self.blocks, np.empty((grown, *self.blocks.shape[1:]))])
            self.free.extend(range(size + grown - 1, size - 1, -1))
        taken = [self.free.pop() for _ in range(n)]
        return np.array(taken, dtype=np.int64)

    def give(self, slots) -> None:
        """The slots of rows that left, free for the next."""
        self.free.extend(np.asarray(slots, dtype=np.int64).tolist())
