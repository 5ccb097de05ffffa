"""The robot vocabulary behaviour specs use: what a state can do and what a guard can read.

A chart writes goals `g1` ... `gN` (g1 is the first goal of the trial's layout), as trial configs
do; at run time they are indices into the layout (g1 = 0), and `none` is "no goal" (an idle
recogniser, a released force). Every action works on the `HighLevelInterface` of one trial; the
compiler checks each call in a spec against the declarations here, and `proactive vocabulary`
lists them.
"""

from __future__ import annotations

from proactive_hri.statecharts.vocabulary import ActionDecl, Arg, FunctionDecl, InputDecl, Vocabulary

ROBOT_VOCABULARY = Vocabulary.of(
    # ---- inputs, refreshed by the loop before every HLC tick ----
    InputDecl("intent", "goal", doc="Goal the intent recogniser currently reads from the human, none when idle."),
    InputDecl("human_active", "bool", doc="|F_H| is above the recogniser's idle threshold."),
    InputDecl(
        "conflict",
        "bool",
        doc="The human is active and the recognised goal differs from the goal the robot aims at.",
    ),
    InputDecl("conflict_for", "number", "s", "How long `conflict` has been true without a break (0 when false)."),
    InputDecl("no_conflict_for", "number", "s", "How long `conflict` has been false without a break (0 when true)."),
    InputDecl("stretch", "number", "N", "Magnitude of the planar stretch force F_str = F_H - F_R (object frame)."),
    InputDecl("speed_to_goal", "number", "m/s", "Tray speed toward the aimed goal (negative when moving away)."),
    InputDecl("aimed_goal", "goal", doc="Goal F_ref points to, none when released."),
    InputDecl("f_ref", "number", "N", "Current |F_ref|."),
    InputDecl(
        "likely_goal",
        "goal",
        doc="Most frequent goal in the perception block's accumulated intent, none before any evidence.",
    ),
    InputDecl("evidence_time", "number", "s", "Time of non-idle intent the perception block has accumulated."),
    InputDecl("idle_for", "number", "s", "How long the human has been idle (|F_H| below idle_force) without a break (0 when active)."),
    InputDecl("time_in_trial", "number", "s", "Time since the trial started."),
    # ---- queries ----
    FunctionDecl("at_goal", (Arg("goal", "goal"),), "bool", "The tray is on the site of this goal."),
    FunctionDecl("at_other_goal", (Arg("goal", "goal"),), "bool", "The tray is on the site of a goal other than this one."),
    FunctionDecl("at_any_goal", (), "bool", "The tray is on any goal site."),
    # ---- actions ----
    ActionDecl(
        "sample_force",
        (Arg("odds", "odds", "the probability of each force level"),),
        "Draw a force level with these odds, then |F_ref| from that level's normal distribution.",
    ),
    ActionDecl("set_force", (Arg("magnitude", "number", "|F_ref|", unit="N"),), "Set |F_ref| (clipped to [F_min, F_max])."),
    ActionDecl(
        "ramp_force",
        (Arg("rate", "number", "change of |F_ref| per second", unit="N/s"),),
        "Change |F_ref| by rate x HLC period (clipped to [F_min, F_max]); call from `during`.",
    ),
    ActionDecl("aim", (Arg("goal", "goal"),), "Point F_ref toward this goal."),
    ActionDecl(
        "adopt_human_goal",
        (),
        "Point F_ref toward the goal the recogniser last read from the human (AHG).",
    ),
    ActionDecl(
        "adopt_perceived_goal",
        (),
        "Point F_ref toward the goal the accumulated intent (`accumulate_intent`) read most often, the aimed "
        "goal excluded: the human's goal perceived over a disagreement (AHG). The last reading if no other "
        "goal was read.",
    ),
    ActionDecl("release", (), "F_ref = 0: passive admittance, the robot follows."),
    ActionDecl("accumulate_intent", (), "Perception block: add this tick's recognised intent to the evidence."),
    ActionDecl(
        "drop_intent_after_idle",
        (Arg("gap", "number", "idle time that ends the human's action", unit="s"),),
        "Perception block: once the human has been idle this long, drop the accumulated evidence (it belongs to an "
        "earlier action, e.g. a holding hand's load before the move).",
    ),
    ActionDecl("reset_intent", (), "Perception block: forget the accumulated evidence."),
    ActionDecl("abort_ramp", (), "Safety abort: release F_ref and bring the robot gradually to rest.", stops=True),
)
