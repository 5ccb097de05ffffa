"""Replay of recorded trials: the recorded sensor streams fed open-loop through a chart's runtime,
where it decides otherwise, and a study folder's trials counted by that."""

from .driver import LIMIT, Replay, run_replay
from .recorded import Recorded, ReplayError, read

__all__ = ["LIMIT", "Recorded", "Replay", "ReplayError", "read", "run_replay"]
