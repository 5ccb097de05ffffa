"""A channel map: how another program's MCAP file (a lab's ROS 2 bag, converted) holds what a replay
feeds the loop, and the trial it was.

```yaml
channel_map: lab_tray                 # a name
streams:                              # each a topic of the file; a stream left out is absent
  human_wrench: {topic: /ft/human}    # geometry_msgs/msg/WrenchStamped or Wrench, task frame, on the tray
  robot_wrench: {topic: /ft/robot}    # ... as the robot-side sensor reads it (the tray's wrench on the grip)
  pose: {topic: /tray/pose}           # geometry_msgs/msg/PoseStamped or Pose: the tray centre, task frame
  twist: {topic: /tray/twist}         # geometry_msgs/msg/TwistStamped or Twist
time: header                          # header (a stamped message's own stamp) or log (the file's log time)
trial:
  robot_goal: g1                      # binds the chart's robot_goal
  goals: {distance: 0.5, angles_deg: [-40, 0, 40], site_radius: 0.05}
  seed: 0                             # the robot's force draws
  sensor_rate: 200                    # Hz of the wrench readings: the filter is designed for it
  start: 0.0                          # s after the file's first mapped message that is the loop's t = 0
  duration: 30.0                      # s at most
```

The file is read with source positions and checked whole (one `file:line:col` line per problem).
The streams are sampled at the chart's control rate: each period holds the newest message of each
stream at or before its time (zero-order hold, as the loop holds a 200 Hz reading); the two
wrenches are taken together, at the newer reading's time. A topic the file lacks, or of another
message type, is one line naming it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from proactive_hri.config import fields
from proactive_hri.config.fields import Goal, Map, Num, Str
from proactive_hri.config.source import LocDict, Where, load_yaml

from ..config import TrialConfig
from ..recording import RecordingError, read_recording
from ..schemas import GOALS, MAX_TRIAL_SECONDS, SEED
from .recorded import STREAMS, Recorded, ReplayError

TYPES = {  # stream -> the ROS 2 message types it may be, stamped first
    "human_wrench": ("geometry_msgs/msg/WrenchStamped", "geometry_msgs/msg/Wrench"),
    "robot_wrench": ("geometry_msgs/msg/WrenchStamped", "geometry_msgs/msg/Wrench"),
    "pose": ("geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/Pose"),
    "twist": ("geometry_msgs/msg/TwistStamped", "geometry_msgs/msg/Twist"),
}
TOPIC = Str("a topic of the file", max_length=1000)
STREAM = Map("where the stream is in the file", {"topic": TOPIC}, required=("topic",), nullable=True)
MAP = Map("a channel map: another program's MCAP file as a replay reads it", {
    "channel_map": Str("a name", max_length=200),
    "doc": Str("free text", max_length=20_000),
    "streams": Map("what a replay feeds the loop: each stream's topic (left out: absent)",
                   {name: STREAM for name in STREAMS}, required=("human_wrench", "pose")),
    "time": Str("which time a message is at: its header's stamp, or the file's log time", enum=("header", "log")),
    "trial": Map("the trial the file holds", {
        "robot_goal": Goal("the robot's goal (binds the chart's robot_goal parameter)", nullable=True),
        "goals": GOALS,
        "seed": SEED,
        "sensor_rate": Num("the wrench readings' rate (the force filter is designed for it)", unit="Hz", above=0.0,
                           maximum=10_000.0),
        "start": Num("when the trial starts, after the file's first mapped message", unit="s", minimum=0.0,
                     maximum=1e6),
        "duration": Num("how much of the file is replayed at most", unit="s", above=0.0, maximum=MAX_TRIAL_SECONDS),
    }, required=("sensor_rate",), nullable=True),
}, required=("channel_map", "streams"))


@dataclass
class ChannelMap:
    path: Path
    raw: LocDict

    @property
    def streams(self) -> dict[str, str]:
        return {name: entry["topic"] for name, entry in (self.raw.get("streams") or {}).items() if entry}

    @property
    def trial(self) -> LocDict:
        return self.raw.get("trial") or LocDict()

    def where(self, *keys) -> Where:
        node, where = self.raw, self.raw.where
        for key in keys:
            if isinstance(node, LocDict) and key in node:
                where, node = node.at(key), node[key]
        return where

    def trial_config(self) -> TrialConfig:
        """The trial as a `TrialConfig` (its chart is the one `--behaviour` names)."""
        trial = self.trial
        goal = trial.get("robot_goal")
        goals = len((trial.get("goals") or {}).get("angles_deg", (-40, 0, 40)))
        if goal is not None and int(str(goal)[1:]) > goals:
            raise ReplayError(f"{self.where('trial', 'robot_goal')}: trial.robot_goal: {goal} is not a goal of this "
                              f"layout (it has g1 to g{goals})")
        raw = LocDict(trial)
        raw.where, raw.key_where = self.where("trial"), dict(getattr(trial, "key_where", {}))
        overrides = LocDict()
        overrides.where, overrides.key_where = raw.where, {}
        duration = float(trial.get("duration", MAX_TRIAL_SECONDS))
        return TrialConfig(path=self.path, raw=raw, name=str(self.raw.get("channel_map")), behaviour_path=self.path,
                           robot_goal=trial.get("robot_goal"), overrides=overrides, goals=dict(trial.get("goals") or {}),
                           plant={"kind": "sim"}, partner=None, seed=int(trial.get("seed", 0)), duration=duration)


def load_map(path: str | Path) -> ChannelMap:
    path = Path(path)
    raw = load_yaml(path)
    if not isinstance(raw, LocDict):
        raise ReplayError(f"{path}:1:1: a channel map must be a mapping of keys to values")
    fields.require(MAP, raw, Where(str(path), 1, 1))
    return ChannelMap(path, raw)


def _yaw(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def _planar(stream: str, message) -> tuple[float, float, float]:
    if stream.endswith("wrench"):
        w = getattr(message, "wrench", message)
        return float(w.force.x), float(w.force.y), float(w.torque.z)
    if stream == "pose":
        p = getattr(message, "pose", message)
        return float(p.position.x), float(p.position.y), _yaw(p.orientation)
    v = getattr(message, "twist", message)
    return float(v.linear.x), float(v.linear.y), float(v.angular.z)


def _messages(path: Path, channel_map: ChannelMap) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """stream -> (times in ns, values (n, 3)), each in time order."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    try:
        recording = read_recording(path)  # every CRC and count checked first: a damaged file is one line
    except RecordingError as exc:
        raise ReplayError(str(exc)) from None
    wanted = channel_map.streams
    for stream, topic in wanted.items():
        where = channel_map.where("streams", stream, "topic")
        if topic not in recording.channels:
            known = ", ".join(sorted(recording.channels)) or "none"
            raise ReplayError(f"{where}: streams.{stream}: {topic} is not a channel of {path} (its channels: {known})")
        schema, encoding = recording.channels[topic]
        if schema not in TYPES[stream] or encoding != "cdr":
            raise ReplayError(f"{where}: streams.{stream}: {topic} holds {schema or 'untyped'} ({encoding}) messages, "
                              f"not {' or '.join(TYPES[stream])} (cdr)")
        if recording.counts.get(topic, 0) == 0:
            raise ReplayError(f"{where}: streams.{stream}: {topic} holds no messages in {path}")
    by_topic = {topic: stream for stream, topic in wanted.items()}
    times: dict = {s: [] for s in wanted}
    values: dict = {s: [] for s in wanted}
    use_header = channel_map.raw.get("time", "header") == "header"
    with path.open("rb") as f:
        for _, channel, message, decoded in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
                topics=list(by_topic)):
            for stream in [s for s, t in wanted.items() if t == channel.topic]:
                stamp = getattr(decoded, "header", None)
                ns = stamp.stamp.sec * 1_000_000_000 + stamp.stamp.nanosec if use_header and stamp is not None \
                    else message.log_time
                times[stream].append(ns)
                values[stream].append(_planar(stream, decoded))
    out = {}
    for stream in wanted:
        t = np.array(times[stream], np.int64)
        order = np.argsort(t, kind="stable")
        out[stream] = (t[order], np.array(values[stream], float).reshape(-1, 3)[order])
    return out


def read_mapped(path: str | Path, channel_map: ChannelMap, control_rate: float = 500.0) -> Recorded:
    """Another program's recording as a replay reads one: the mapped streams sampled per period."""
    path = Path(path)
    if not path.is_file():
        raise ReplayError(f"{path}: no such recording")
    streams = _messages(path, channel_map)
    trial = channel_map.trial
    first = min(int(t[0]) for t, _ in streams.values())
    last = max(int(t[-1]) for t, _ in streams.values())
    t0 = first + int(round(float(trial.get("start", 0.0)) * 1e9))
    span = min((last - t0) / 1e9, float(trial.get("duration", MAX_TRIAL_SECONDS)))
    if span <= 0:
        raise ReplayError(f"{channel_map.where('trial', 'start')}: trial.start is past the end of {path}'s mapped streams")
    n = int(math.floor(span * control_rate)) + 1
    t = np.arange(n) / control_rate
    at = t0 + np.rint(t * 1e9).astype(np.int64)
    sampled, stamps = {}, []
    for stream in STREAMS:
        if stream not in streams:
            sampled[stream] = None
            continue
        times, values = streams[stream]
        i = np.searchsorted(times, at, side="right") - 1  # the newest at or before each period
        held = np.maximum(i, 0)
        v = values[held].copy()
        v[i < 0] = 0.0  # before the stream's first message: nothing yet
        sampled[stream] = v
        if stream.endswith("wrench"):
            stamps.append(np.where(i < 0, t0, times[held]))
    force_t = (np.max(stamps, axis=0) - t0) / 1e9  # the newer of the two readings, on the loop's clock
    rate = float(trial.get("sensor_rate", 200.0))
    return Recorded(path, t, sampled["pose"], sampled["twist"], sampled["robot_wrench"], sampled["human_wrench"],
                    force_t, metadata={"config": {"sensor_rate_hz": repr(rate)}}, external=True)
