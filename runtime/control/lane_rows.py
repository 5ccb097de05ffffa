"""The rows the lock-step engine records: each trial's kept as arrays, handed to its recorder when it ends.

A recorded period writes every recorded trial's row into that trial's current block, in one
assignment; a block that fills is set aside and the trial starts another. Blocks live in a pool
by slot (plant/pool.py), so trials joining and leaving the batch copy nothing. No row is ever a
Python tuple here: the recorder keeps the trial's rows as one array (`Recorder.add_block`).
"""

from __future__ import annotations

import numpy as np

from proactive_hri.plant.pool import BlockPool

from .recorder import COLUMNS

CHUNK = 64  # rows in one block of a trial


class LaneRows:
    """`columns`: the recorder columns kept (None: all); a trial's rows are handed over with every
    column, those not kept NaN (a reader of the recording, an estimate's checks, reads only some)."""

    def __init__(self, columns: tuple | None = None):
        self.columns = None if columns is None or set(columns) >= set(COLUMNS) else \
            tuple(c for c in COLUMNS if c in set(columns))
        self.at = None if self.columns is None else [COLUMNS.index(c) for c in self.columns]  # their places
        self.pool = BlockPool((CHUNK, len(COLUMNS) if self.at is None else len(self.at)))
        self.full: dict[int, list[np.ndarray]] = {}  # lane -> its filled blocks, in order

    def join(self, n: int) -> np.ndarray:
        """Slots for `n` trials joining: each its first, empty block."""
        return self.pool.take(n)

    def write(self, lanes, slots: np.ndarray, fill: np.ndarray, values: np.ndarray) -> np.ndarray:
        """One row each (`values` (k, columns)) for the trials `lanes` (a list) in their blocks
        `slots`, at `fill`; returns the blocks' new fill."""
        blocks = self.pool.blocks
        blocks[slots, fill] = values
        fill = fill + 1
        for i in np.flatnonzero(fill == CHUNK).tolist():
            self.full.setdefault(lanes[i], []).append(blocks[slots[i]].copy())
            fill[i] = 0
        return fill

    def take(self, lane: int, slot: int, fill: int) -> np.ndarray:
        """Every row of a trial that leaves, (rows, columns); its slot is free again."""
        blocks = self.full.pop(lane, [])
        blocks.append(self.pool.blocks[slot, :fill])
        rows = np.concatenate(blocks)  # (a copy: the slot is given back next)
        self.pool.give([slot])
        if self.at is not None:
            every = np.full((len(rows), len(COLUMNS)), np.nan)
            every[:, self.at] = rows
            rows = every
        return rows
