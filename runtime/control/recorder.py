"""Records every signal of a trial, one row per 500 Hz period, and writes it as CSV.

The scalar loop appends rows as tuples (one append per period), turned into a numpy array once,
at the end; the lock-step engine hands its rows over as one array (`add_block`), which stays an
array until someone asks for the tuples.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

COLUMNS = (
    "t",
    "x", "y", "yaw",  # tray pose (task frame): m, m, rad
    "vx", "vy", "wz",  # tray twist: m/s, m/s, rad/s
    "cmd_vx", "cmd_vy", "cmd_wz",  # commanded grip twist
    "FR_x", "FR_y", "FR_tz",  # filtered robot-side wrench F_R^S (task frame): N, N, N m
    "FH_x", "FH_y", "FH_tz",  # filtered human wrench F_H (task frame)
    "Fstr_x", "Fstr_y", "Fstr_tz",  # stretch F_H - F_R (object frame)
    "Fref_x", "Fref_y",  # F_ref (task frame), N
    "Fact_x", "Fact_y",  # F_act (task frame), N
    "intent",  # recognised goal index, -1 = idle (the CSV writes g1, g2, ... and none)
    "state",  # index into Recorder.states
)


class Recorder:
    """`every`: keep one period in `every` (and the last); 1 keeps all. States change only on HLC
    ticks, so a recorder at the HLC rate still gives exact dwell times."""

    def __init__(self, every: int = 1):
        if every < 1:
            raise ValueError(f"record every must be >= 1 period, got {every}")
        self.every = every
        self._rows: list[tuple] = []
        self._block: np.ndarray | None = None  # rows handed over as an array, before `_rows`
        self.states: list[str] = []
        self._state_index: dict[str, int] = {}
        self._data: np.ndarray | None = None

    def state_id(self, name: str) -> int:
        index = self._state_index.get(name)
        if index is None:
            index = self._state_index[name] = len(self.states)
            self.states.append(name)
        return index

    def add_block(self, block: np.ndarray) -> None:
        """Rows recorded elsewhere, as an array (rows, len(COLUMNS)), after those already here."""
        if self._rows:
            self._rows.extend(_tuples(block))
        elif len(block):
            self._block = block if self._block is None else np.concatenate([self._block, block])
        self._data = None

    @property
    def rows(self) -> list[tuple]:
        """Every row as a tuple, (t, ..., intent, state) with the last two ints; the list the
        scalar loop appends to."""
        if self._block is not None:
            self._rows[:0] = _tuples(self._block)
            self._block = None
        return self._rows

    def __len__(self) -> int:
        return len(self._rows) + (0 if self._block is None else len(self._block))

    @property
    def data(self) -> np.ndarray:
        if self._block is not None and not self._rows:
            return self._block
        rows = self.rows
        if self._data is None or len(self._data) != len(rows):
            self._data = np.array(rows, dtype=float).reshape(-1, len(COLUMNS))
        return self._data

    def column(self, name: str) -> np.ndarray:
        return self.data[:, COLUMNS.index(name)]

    def state_names(self) -> list[str]:
        return [self.states[int(i)] for i in self.column("state")]

    def write_csv(self, path: str | Path) -> None:
        """Every row, numbers as Python writes them; the intent as a goal's name (`g1`, ..., `none` when
        idle) and the state as its path, as a user's files name them."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        state_col, intent_col = COLUMNS.index("state"), COLUMNS.index("intent")
        with path.open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(COLUMNS)
            for row in self.rows:
                out = [repr(v) for v in row]
                out[state_col] = self.states[int(row[state_col])]
                out[intent_col] = goal_name(int(row[intent_col]))
                writer.writerow(out)


def goal_name(index: int) -> str:
    """A recorded goal index as a user writes it: 0 -> g1, ...; -1 (idle, no goal) -> none."""
    return "none" if index < 0 else f"g{index + 1}"


def _tuples(block: np.ndarray) -> list[tuple]:
    """The rows of `block` as the scalar loop records them: floats, then the intent and the state as ints."""
    marks = block[:, -2:].astype(np.int64).tolist()
    return [(*values, intent, state) for values, (intent, state) in zip(block[:, :-2].tolist(), marks)]
