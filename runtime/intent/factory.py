"""The recogniser a trial uses, from the behaviour's parameters and the trial's goal layout.

By default the LDA with the model shipped in runtime/intent/models/default.json. A behaviour
that declares the parameter `intent_lda: false` gets the force-direction placeholder instead,
which needs no model file (the data-collection charts in specs/intent/ do, so data can be
collected before any model exists, or for a layout no model was trained for). `model` (a path)
replaces the default model; `idle_force` (N) is the idle threshold.
"""

from __future__ import annotations

import os
from functools import lru_cache
from pathlib import Path

from ..files import version
from .model import IntentModel, load_model
from .placeholder import ForceDirectionRecognizer
from .recognizer import LdaRecognizer

DEFAULT_MODEL = Path(__file__).parent / "models" / "default.json"


@lru_cache(maxsize=8)
def _cached(path: str, known: tuple) -> IntentModel:
    return load_model(path)


def load_cached(path: str | Path) -> IntentModel:
    """`load_model`, parsed once per file version (a study builds many trials)."""
    path = Path(os.path.abspath(path))  # (not resolve(): a study asks for the same file per trial)
    try:
        known = version(path.stat())
    except OSError:
        return load_model(path)  # raises the clear error
    return _cached(str(path), known)


def make_recognizer(parameters, layout, model: str | Path | None = None):
    """The recogniser for a trial; `IntentModelError` at build time if the model cannot be used."""
    idle_force = float(parameters["idle_force"])
    if parameters.get("intent_lda", True) is False:
        return ForceDirectionRecognizer(layout.positions, idle_force)
    return LdaRecognizer(load_cached(model if model is not None else DEFAULT_MODEL), layout.positions, idle_force)
