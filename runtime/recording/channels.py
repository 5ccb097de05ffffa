"""The channels of a trial's recording: topic, message type, rate and units, in one table.

Every 500 Hz period is one message on each `PERIODIC` channel; `SPARSE` channels carry one message
per happening. Where a standard ROS 2 message fits, the channel is that message (CDR, its ROS 2
definition as the schema), so Foxglove and ROS 2 tools read it as they read a bag; the rest are
JSON with a JSON Schema. The README's channel table is this table (a test holds them equal).

A stamped message's header stamp is the period's time (its log time), except a raw wrench's: the
time of the sensor reading it holds, on the plant's clock (what a replay feeds the filter with).
Planar quantities go into 3D messages as the plane z = 0: a force (fx, fy) with a torque tz about
z, a twist (vx, vy) with wz, a pose (x, y) with the yaw as a quaternion about z.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

FRAME = "task"  # every stamped message's frame_id: the tray plane, origin at the tray's start

_SEP = "=" * 80 + "\n"
_TIME = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
_HEADER = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n"
_VECTOR3 = "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n"

# ROS 2 message definitions as rosbag2 stores them: the type, then each type it uses.
ROS2_DEFINITIONS = {
    "geometry_msgs/msg/WrenchStamped": "std_msgs/Header header\ngeometry_msgs/Wrench wrench\n" + _SEP + _HEADER + _SEP
    + _TIME + _SEP + "MSG: geometry_msgs/Wrench\nVector3 force\nVector3 torque\n" + _SEP + _VECTOR3,
    "geometry_msgs/msg/TwistStamped": "std_msgs/Header header\ngeometry_msgs/Twist twist\n" + _SEP + _HEADER + _SEP
    + _TIME + _SEP + "MSG: geometry_msgs/Twist\nVector3 linear\nVector3 angular\n" + _SEP + _VECTOR3,
    "geometry_msgs/msg/PoseStamped": "std_msgs/Header header\ngeometry_msgs/Pose pose\n" + _SEP + _HEADER + _SEP
    + _TIME + _SEP + "MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n" + _SEP
    + "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n" + _SEP
    + "MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
}


@dataclass(frozen=True)
class Channel:
    topic: str
    schema: str  # a ROS 2 type (geometry_msgs/msg/...) or the name of a JSON schema
    rate: str  # "500 Hz": one message per control period; otherwise when it happens
    units: str
    doc: str
    columns: tuple[str, ...] = ()  # periodic: the recorded columns the message is made of, in order
    fields: dict | None = None  # JSON: property -> JSON Schema of its value
    stamp: str | None = None  # the column its header stamp comes from (default: the period's time, its log time)

    @property
    def encoding(self) -> str:
        """The MCAP message encoding: cdr for a ROS 2 type, json otherwise."""
        return "cdr" if self.schema in ROS2_DEFINITIONS else "json"

    @property
    def schema_encoding(self) -> str:
        return "ros2msg" if self.encoding == "cdr" else "jsonschema"

    def schema_data(self) -> bytes:
        if self.encoding == "cdr":
            return ROS2_DEFINITIONS[self.schema].encode()
        schema = {"title": self.schema, "description": self.doc, "type": "object",
                  "properties": self.fields, "required": list(self.fields)}
        return json.dumps(schema, sort_keys=True).encode()


_NUMBER = {"type": ["number", "null"]}  # null: a non-finite value (JSON has no NaN)
_TEXT = {"type": "string"}

PERIODIC = (
    Channel("/tray/pose", "geometry_msgs/msg/PoseStamped", "500 Hz", "m; yaw (rad) as a quaternion about z",
            "the tray's pose", ("x", "y", "yaw")),
    Channel("/tray/twist", "geometry_msgs/msg/TwistStamped", "500 Hz", "m/s, rad/s",
            "the tray's twist", ("vx", "vy", "wz")),
    Channel("/robot/cmd_twist", "geometry_msgs/msg/TwistStamped", "500 Hz", "m/s, rad/s",
            "the twist commanded to the robot's grip (after the safety supervisor)", ("cmd_vx", "cmd_vy", "cmd_wz")),
    Channel("/wrench/robot/raw", "geometry_msgs/msg/WrenchStamped", "500 Hz", "N, N m",
            "the robot-side sensor's latest reading F_R^S, unfiltered (held between readings); stamped with the reading's time",
            ("FRraw_x", "FRraw_y", "FRraw_tz"), stamp="force_t"),
    Channel("/wrench/human/raw", "geometry_msgs/msg/WrenchStamped", "500 Hz", "N, N m",
            "the human's wrench on the tray F_H, unfiltered (held between readings); stamped with the reading's time",
            ("FHraw_x", "FHraw_y", "FHraw_tz"), stamp="force_t"),
    Channel("/wrench/robot/filtered", "geometry_msgs/msg/WrenchStamped", "500 Hz", "N, N m",
            "F_R^S through the low-pass filter", ("FR_x", "FR_y", "FR_tz")),
    Channel("/wrench/human/filtered", "geometry_msgs/msg/WrenchStamped", "500 Hz", "N, N m",
            "F_H through the low-pass filter", ("FH_x", "FH_y", "FH_tz")),
    Channel("/force/act", "proactive.ActionForce", "500 Hz", "N",
            "the robot's action force F_act (task frame)", ("Fact_x", "Fact_y"), {"x": _NUMBER, "y": _NUMBER}),
    Channel("/force/ref", "proactive.ReferenceForce", "500 Hz", "N",
            "the reference F_ref the action force approaches (task frame)", ("Fref_x", "Fref_y"),
            {"x": _NUMBER, "y": _NUMBER}),
    Channel("/force/stretch", "proactive.StretchForce", "500 Hz", "N, N m",
            "the stretch force F_str = F_H - F_R (object frame)", ("Fstr_x", "Fstr_y", "Fstr_tz"),
            {"x": _NUMBER, "y": _NUMBER, "tz": _NUMBER}),
    Channel("/intent", "proactive.Intent", "500 Hz", "goal name; scores: LDA decision values",
            "the recognised goal (g1, ..., none when idle) and the recogniser's score per goal, held between its readings",
            ("intent", "scores"), {"intent": _TEXT, "scores": {"type": ["array", "null"], "items": _NUMBER}}),
)

SPARSE = (
    Channel("/hlc/state", "proactive.ActiveState", "on change", "-",
            "the active state's path, at the first period and whenever it changes", fields={"state": _TEXT}),
    Channel("/hlc/transition", "proactive.Transition", "on transition", "-",
            "each transition the high-level controller took", fields={"source": _TEXT, "target": _TEXT}),
    Channel("/protocol/event", "proactive.ProtocolEvent", "on event", "-",
            "the protocol's events (beeps, grasp, goal reached) and the partner's (lead, follow, ...)",
            fields={"source": _TEXT, "name": _TEXT, "detail": _TEXT}),
)

CHANNELS = PERIODIC + SPARSE

# Metadata records (name -> what it holds; every value a string, JSON where it is structured).
METADATA = {
    "config": "the trial as it ran: its config file's text, the chart's name, every parameter resolved, "
              "each chart file reached with its sha256 and text, seed, partner, plant, goals, the force sensor's rate "
              "the filter was designed for, proactive's version",
    "outcome": "the trial's summary, as `proactive run --json` prints it",
}


def by_topic(topic: str) -> Channel:
    for channel in CHANNELS:
        if channel.topic == topic:
            return channel
    raise KeyError(topic)


def column_unit(name: str) -> str:
    """The unit a recorded column's exported name ends in (`x_m`, `FH_tz_Nm`)."""
    if name in ("x", "y"):
        return "m"
    if name == "yaw":
        return "rad"
    if name.endswith(("vx", "vy")):
        return "m_s"
    if name.endswith("wz"):
        return "rad_s"
    return "Nm" if name.endswith("_tz") else "N"
