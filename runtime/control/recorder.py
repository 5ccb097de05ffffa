"""Records every signal of a trial, one row per 500 Hz period, and writes it: an MCAP recording
(runtime/recording/, every channel) or, as an export, CSV (the rows' columns).

The scalar loop appends rows as tuples (one append per period), turned into a numpy array once,
at the end, and beside each row the period's raw wrenches, their reading's time and the
recogniser's scores (`extras`: references to objects the period made anyway); the readings the
loop skips because no HLC tick reads them are computed from the rows after its periods
(`fill_readings`). The lock-step engine hands its rows over as one
array (`add_block`), which stays an array until someone asks for the tuples. Nothing is encoded
during the trial: the recording is written from the rows after it.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from ..files import replace_file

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
        self.extras: list[tuple] = []  # per scalar-loop row: (raw robot wrench, raw human wrench, scores or None,
        #                                the raw readings' time on the plant's clock)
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

    def fill_readings(self, first: int, recognizer, rates) -> None:
        """The recogniser's readings the scalar loop skipped (those no HLC tick reads), computed
        from rows `first` on -- rows of consecutive periods, the first at a period the loop
        computed or was handed its reading -- with the inputs the loop would have passed, so the
        rows hold what a loop computing every reading would have recorded, bit for bit."""
        rows, extras = self._rows, self.extras
        t_col, intent_col = COLUMNS.index("t"), COLUMNS.index("intent")
        x, fh, fstr = COLUMNS.index("x"), COLUMNS.index("FH_x"), COLUMNS.index("Fstr_x")
        scored = hasattr(recognizer, "last_scores")
        intent_every, hlc_every = rates.intent_every, rates.hlc_every
        shift = len(extras) - len(rows)  # rows handed over as a block (the engine's) have no extras
        held = None  # (intent, scores) of a skipped reading, until the next reading
        for i in range(first, len(rows)):
            row = rows[i]
            k = round(row[t_col] * rates.control)  # the row's period (t = k / control rate)
            if k % intent_every == 0:
                phase = k % hlc_every
                if phase == 0 or phase > hlc_every - intent_every:  # the loop computed it
                    held = None
                    continue
                intent = recognizer(row[fh:fh + 3], row[x:x + 3], row[x + 3:x + 6], row[fstr:fstr + 3])
                held = (-1 if intent is None else intent, recognizer.last_scores if scored else None)
            if held is not None:
                rows[i] = (*row[:intent_col], held[0], row[intent_col + 1])
                extra = extras[i + shift]
                extras[i + shift] = (extra[0], extra[1], held[1], *extra[3:])
        self._data = None  # an array made before is of the rows as they were

    def write(self, path: str | Path, happenings=(), metadata=None) -> Path:
        """The recording, in the format the suffix names: `.mcap` (every channel, `happenings` (t,
        topic, JSON object) and `metadata` records), else CSV (the rows alone)."""
        if Path(path).suffix.lower() == ".mcap":
            from ..recording import write_recording  # mcap only when an .mcap is written

            changes = self.state_changes()
            return write_recording(path, self.columns(), sorted([*changes, *happenings], key=lambda h: h[0]),
                                   metadata or {})
        self.write_csv(path)
        return Path(path)

    def columns(self) -> dict:
        """Every recorded quantity by name, one value per row: COLUMNS, the raw wrenches
        (`FRraw_x`, ..., `FHraw_tz`) and their reading's time `force_t` (s, the plant's clock), and
        `scores` (rows x goals; NaN before the first reading)."""
        data = self.data
        if len(self.extras) != len(data):
            raise ValueError("the raw wrenches and the recogniser's scores are recorded by the scalar loop only "
                             f"({len(self.extras)} of {len(data)} rows have them)")
        out = {name: data[:, i] for i, name in enumerate(COLUMNS)}
        out["intent"] = out["intent"].astype(np.int64)
        raw = np.array([(*e[0], *e[1], e[3]) for e in self.extras], dtype=float).reshape(-1, 7)
        for i, name in enumerate(("FRraw_x", "FRraw_y", "FRraw_tz", "FHraw_x", "FHraw_y", "FHraw_tz", "force_t")):
            out[name] = raw[:, i]
        widths = {len(e[2]) for e in self.extras if e[2] is not None}
        if len(widths) == 1:
            (width,) = widths
            out["scores"] = np.array([e[2] if e[2] is not None else (math.nan,) * width for e in self.extras], dtype=float)
        else:  # a recogniser without scores (or none yet)
            out["scores"] = None
        return out

    def state_changes(self) -> list[tuple[float, str, dict]]:
        """(t, "/hlc/state", {"state": path}) at the first row and wherever the state changes."""
        if not len(self):
            return []
        t, state = self.column("t"), self.column("state").astype(np.int64)
        at = np.flatnonzero(np.concatenate([[True], state[1:] != state[:-1]]))
        return [(float(t[i]), "/hlc/state", {"state": self.states[int(state[i])]}) for i in at.tolist()]

    def write_csv(self, path: str | Path) -> None:
        """Every row, numbers as Python writes them; the intent as a goal's name (`g1`, ..., `none` when
        idle) and the state as its path, as a user's files name them. Written beside and renamed over
        `path`: a disk that refuses part of it leaves no torn CSV."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        state_col, intent_col = COLUMNS.index("state"), COLUMNS.index("intent")

        def write(stream) -> None:
            text = io.TextIOWrapper(stream, encoding="utf-8", newline="")
            writer = csv.writer(text)
            writer.writerow(COLUMNS)
            for row in self.rows:
                out = [repr(v) for v in row]
                out[state_col] = self.states[int(row[state_col])]
                out[intent_col] = goal_name(int(row[intent_col]))
                writer.writerow(out)
            text.flush()
            text.detach()  # the stream is replace_file's to close

        replace_file(path, write)


def goal_name(index: int) -> str:
    """A recorded goal index as a user writes it: 0 -> g1, ...; -1 (idle, no goal) -> none."""
    return "none" if index < 0 else f"g{index + 1}"


def _tuples(block: np.ndarray) -> list[tuple]:
    """The rows of `block` as the scalar loop records them: floats, then the intent and the state as ints."""
    marks = block[:, -2:].astype(np.int64).tolist()
    return [(*values, intent, state) for values, (intent, state) in zip(block[:, :-2].tolist(), marks)]
