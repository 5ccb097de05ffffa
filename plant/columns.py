"""Per-trial arrays declared as a dataclass's fields, joined and kept together.

The lock-step plant keeps each running trial's numbers as one column of arrays over the trials,
the trial axis last ((n,), (3, n), (G, n)) or, where a field is declared `first_axis()`, first
((n, 2)). A class declares its arrays as the fields of a dataclass (typed, a comment each; with
`eq=False, repr=False` where the class has behaviour, so it keeps object's identity and repr);
`join` appends other trials' columns as trials join, `keep` keeps the staying columns by index as
trials end (`take`: a third to a fifth of a boolean mask's cost).
"""

from __future__ import annotations

from dataclasses import field, fields

import numpy as np

_AXIS = "trial_axis"


def first_axis():
    """A field whose trial axis is its first."""
    return field(metadata={_AXIS: 0})


def join(arrays, joining) -> None:
    """`joining`'s columns (a dataclass of the same fields) follow `arrays`' own, field by field."""
    for f in fields(arrays):
        both = getattr(arrays, f.name), getattr(joining, f.name)
        setattr(arrays, f.name, np.concatenate(both, axis=f.metadata.get(_AXIS, -1)))


def keep(arrays, kept: np.ndarray) -> None:
    """Only the columns at the indices `kept` stay, in that order."""
    for f in fields(arrays):
        setattr(arrays, f.name, getattr(arrays, f.name).take(kept, axis=f.metadata.get(_AXIS, -1)))


def column(values, dtype=float) -> np.ndarray:
    """One number per trial, as a new array."""
    return np.array(list(values), dtype=dtype)
