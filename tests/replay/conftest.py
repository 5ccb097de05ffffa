"""What the replay tests share: `proactive` in this process (fast) and as a user runs it (a subprocess),
both from a folder outside the checkout; a lab's ROS 2 bag made from one of our recordings (the same
trial under other topic names, the wrenches only when a reading is new, at its own stamp, on an epoch
clock) and its channel map."""

import json
import math
import subprocess
import sys
from types import SimpleNamespace

import pytest
from mcap_ros2.writer import Writer

from proactive_hri.runtime.recording import read_recording
from proactive_hri.runtime.recording.channels import ROS2_DEFINITIONS

from proactive_hri.runtime.cli.main import main


@pytest.fixture
def cli(tmp_path, monkeypatch, capsys):
    """`cli(*args)` -> (exit code, stdout, stderr) of `proactive ARGS` run in tmp_path."""
    monkeypatch.chdir(tmp_path)

    def run(*args):
        code = main([str(a) for a in args])
        out, err = capsys.readouterr()
        return code, out, err

    return run


def proactive(*args, cwd):
    return subprocess.run([sys.executable, "-m", "proactive_hri", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


def as_json(out: str):
    return json.loads(out)


# ---- a lab's bag

EPOCH = 1_700_000_000  # s: the lab's clock
TOPICS = {"human_wrench": "/lab/ft_human", "robot_wrench": "/lab/ft_robot", "pose": "/lab/tray_pose",
          "twist": "/lab/tray_twist"}


def _stamp(seconds: float) -> dict:
    ns = EPOCH * 1_000_000_000 + int(round(seconds * 1e9))
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def write_bag(recording, path, leave_out=()):
    table = read_recording(recording).table()
    with open(path, "wb") as f:
        writer = Writer(f)
        schemas = {name: writer.register_msgdef(name, ROS2_DEFINITIONS[name]) for name in ROS2_DEFINITIONS}
        last = None
        vec = lambda x, y, z: {"x": float(x), "y": float(y), "z": float(z)}  # noqa: E731
        for k, t in enumerate(table["t_s"].tolist()):
            header = {"stamp": _stamp(t), "frame_id": "lab"}
            log = EPOCH * 1_000_000_000 + int(round(t * 1e9))
            yaw = table["yaw_rad"][k]
            pose = {"header": header, "pose": {"position": vec(table["x_m"][k], table["y_m"][k], 0),
                                               "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2),
                                                               "w": math.cos(yaw / 2)}}}
            twist = {"header": header, "twist": {"linear": vec(table["vx_m_s"][k], table["vy_m_s"][k], 0),
                                                 "angular": vec(0, 0, table["wz_rad_s"][k])}}
            out = {"pose": ("geometry_msgs/msg/PoseStamped", pose), "twist": ("geometry_msgs/msg/TwistStamped", twist)}
            reading = table["force_t_s"][k]
            if reading != last:
                last = reading
                for side, stream in (("FH", "human_wrench"), ("FR", "robot_wrench")):
                    out[stream] = ("geometry_msgs/msg/WrenchStamped", {
                        "header": {"stamp": _stamp(reading), "frame_id": "lab"},
                        "wrench": {"force": vec(table[f"{side}raw_x_N"][k], table[f"{side}raw_y_N"][k], 0),
                                   "torque": vec(0, 0, table[f"{side}raw_tz_Nm"][k])}})
            for stream, (schema, message) in out.items():
                if stream not in leave_out:
                    writer.write_message(TOPICS[stream], schemas[schema], message, log_time=log, publish_time=log)
        writer.finish()
    return path


def map_text(recording, leave_out=()) -> str:
    """The channel map of that bag, its trial as the recording's."""
    import json

    config = read_recording(recording).metadata["config"]
    goal = config.get("robot_goal") or None
    streams = "\n".join(f"  {s}: {{topic: {t}}}" for s, t in TOPICS.items() if s not in leave_out)
    goals = json.loads(config["goals"])
    return (f"channel_map: lab\nstreams:\n{streams}\ntime: header\ntrial:\n"
            + (f"  robot_goal: {goal}\n" if goal else "")
            + f"  goals: {json.dumps(goals)}\n  seed: {config['seed']}\n  sensor_rate: 200\n")


@pytest.fixture
def bag():
    return SimpleNamespace(write=write_bag, map_text=map_text, topics=TOPICS)
