"""What a replay reads from a recording: the sensor streams period by period, what the chart
decided then, and the trial it was.

The streams are the four the loop reads from its plant -- both raw wrenches with the time of
their reading, the tray's pose and twist -- one value per 500 Hz period. The decisions are the
recorded transitions and active state; the trial is the config record of the metadata (its
config's text, every chart file's text, the resolved parameters, the seed).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from proactive_hri.config.errors import InputError

from ..recording import RecordingError, read_recording
from ..recording.channels import by_topic

# The streams a replay feeds the loop: name -> (our channel, what it is, what reads it).
STREAMS = {
    "pose": ("/tray/pose", "the tray's pose"),
    "twist": ("/tray/twist", "the tray's twist"),
    "robot_wrench": ("/wrench/robot/raw", "the robot-side wrench"),
    "human_wrench": ("/wrench/human/raw", "the human's wrench"),
}


class ReplayError(InputError):
    """A recording, chart or flag a replay cannot use; the message is one line (exit 2)."""


@dataclass
class Recorded:
    """One recorded trial, as a replay reads it. Arrays hold one entry per period; absent streams
    (an external recording's map may leave one out) are None."""

    path: Path
    t: np.ndarray  # s, the loop's clock: period k at k / control rate
    pose: np.ndarray | None  # (n, 3): x, y, yaw
    twist: np.ndarray | None  # (n, 3): vx, vy, wz
    robot_wrench: np.ndarray | None  # (n, 3): fx, fy, tz as the robot-side sensor read it
    human_wrench: np.ndarray | None  # (n, 3)
    force_t: np.ndarray  # s, the time of the reading each period holds
    transitions: list = field(default_factory=list)  # (t, source, target), the loop's clock
    states: list | None = None  # the active state's path per period ("waiting for grasp" before the grasp)
    partner_events: list = field(default_factory=list)  # (t, name, detail)
    metadata: dict = field(default_factory=dict)
    recorded: dict = field(default_factory=dict)  # name -> per period, what the loop computed (Fref, Fact, Fstr, intent)
    external: bool = False  # read through a channel map: no trial config, no decisions to compare

    def __len__(self) -> int:
        return len(self.t)

    @property
    def config(self) -> dict[str, str]:
        return self.metadata.get("config", {})

    @property
    def summary(self) -> dict | None:
        """The recorded trial's `proactive run --json` object, if the recording holds it."""
        text = self.metadata.get("outcome", {}).get("summary")
        try:
            return json.loads(text) if text else None
        except ValueError:
            return None

    def missing(self) -> list[str]:
        """The streams this recording does not hold."""
        return [name for name in STREAMS if getattr(self, name) is None]


def _happenings(recording, topic: str) -> list[tuple[float, dict]]:
    if topic not in recording.channels:
        return []
    times = (recording.log_times[topic] / 1e9).tolist()
    try:
        return list(zip(times, recording.messages(topic)))
    except ValueError:
        raise ReplayError(f"{recording.path}: {topic} holds a message that is not JSON") from None


def read(path: str | Path) -> Recorded:
    """A recording of `proactive run --record` (or a robot session's), checked whole first."""
    path = Path(path)
    if path.is_dir():
        raise ReplayError(f"{path}: is a folder (a study folder is replayed with --behaviour; a recording is a .mcap file)")
    if not path.exists():
        raise ReplayError(f"{path}: no such recording")
    try:
        recording = read_recording(path)
    except RecordingError as exc:
        raise ReplayError(str(exc)) from None
    if "config" not in recording.metadata:
        raise ReplayError(f"{path}: no trial config in its metadata (not a recording proactive made); "
                          "replay another program's recording with --map and --behaviour")
    streams, stamps = {}, None
    t = None
    for name, (topic, what) in STREAMS.items():
        if topic not in recording.channels:
            streams[name] = None
            continue
        try:
            log_s, values, stamp = recording.planar(topic)
        except RecordingError as exc:
            raise ReplayError(str(exc)) from None
        if t is None:
            t = log_s
        elif len(log_s) != len(t):
            raise ReplayError(f"{path}: {topic} has {len(log_s)} messages, {STREAMS['pose'][0]} {len(t)}: "
                              "not one message per period")
        streams[name] = values
        if by_topic(topic).stamp == "force_t":
            stamps = stamp
    if t is None or stamps is None:
        raise ReplayError(f"{path}: no channel {STREAMS['human_wrench'][0]} (the human's wrench, which every chart "
                          "reads: the grasp, the filter, the recogniser)")
    states = None
    changes = _happenings(recording, "/hlc/state")
    if changes:
        states, i, current = [], 0, None
        for now in t.tolist():
            while i < len(changes) and changes[i][0] <= now + 1e-12:
                current = changes[i][1].get("state")
                i += 1
            states.append(current)
    transitions = [(at, m.get("source"), m.get("target")) for at, m in _happenings(recording, "/hlc/transition")]
    partner = [(at, m.get("name"), m.get("detail")) for at, m in _happenings(recording, "/protocol/event")
               if m.get("source") == "partner"]
    recorded = {}
    for topic, name in (("/force/ref", "Fref"), ("/force/act", "Fact"), ("/force/stretch", "Fstr")):
        if topic in recording.channels and recording.counts[topic] == len(t):
            objs = recording.messages(topic)
            keys = by_topic(topic).fields
            recorded[name] = np.array([[np.nan if o.get(k) is None else o.get(k) for k in keys] for o in objs], float)
    if "/intent" in recording.channels and recording.counts["/intent"] == len(t):
        recorded["intent"] = [o.get("intent") for o in recording.messages("/intent")]
    return Recorded(path, t, streams["pose"], streams["twist"], streams["robot_wrench"], streams["human_wrench"],
                    stamps, transitions, states, partner, recording.metadata, recorded)


def check_periods(recorded: Recorded, control_rate: float) -> None:
    """One sample per control period from period 0 on, as the loop read them (a study records 1 in 10)."""
    n = len(recorded)
    if n == 0:
        raise ReplayError(f"{recorded.path}: holds no periods")
    k = np.rint(recorded.t * control_rate)
    if k[0] != 0 or (n > 1 and not np.all(np.diff(k) == 1)):
        step = int(np.median(np.diff(k))) if n > 1 else 0
        said = f"one period in {step}" if step > 1 else "periods with gaps"
        raise ReplayError(f"{recorded.path}: records {said} at {control_rate:g} Hz; a replay needs every period "
                          "(record the trial with `proactive run --record`)")
