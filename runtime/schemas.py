"""The declared schema of every config kind a user hands proactive, but charts (`statecharts/schema.py`).

One declaration per kind — trial, study, population, hardware — checks a file as the located
reader parsed it (every problem at its `file:line:col`) and is the JSON Schema editors get
(`proactive schema --kind KIND`, shipped in `specs/schemas/`). What a value means (a behaviour
that exists, a population with enough subjects, limits within the robot's) is checked by each
kind's loader after this.

Upper bounds keep the program finite where a value sets how long it runs or how much it holds:
a trial's simulated time is at most an hour (the paper's trials take seconds; an hour of
simulation is about 20 s of CPU), a study at most a million trials, a population and a study at
most 10,000 subjects and a sweep at most 200 points (what `proactive check` serves in seconds), a
list or a mapping at most what a person writes by hand. Physical bounds are generous multiples of the paper's setup (a
2.1 kg tray of 61 cm, goals 0.5 m away), so any real tray fits and no NaN or infinity gets in.
"""

from __future__ import annotations

import json
from pathlib import Path

from proactive_hri.plant.humans.model import EVENTS
from proactive_hri.plant.humans.params import COMMITMENTS, DECLARED
from proactive_hri.plant.tray import TrayParams
from proactive_hri.plant.ur.config import HARDWARE  # declared with the loader it drives
from proactive_hri.config.fields import (AnyOf, Bool, Field, Free, Goal, Int, ListOf, Map, Num, Provenance, Str,
                                              Tagged, json_schema)

from .paths import specs_dir

NAME = r"[A-Za-z_][A-Za-z0-9_]*"
# `parameter` (the trial's own chart) or `chart.parameter` (by its declaring chart), either with `.entry` of a table
DOTTED = rf"{NAME}(\.{NAME}){{0,2}}"
MAX_TRIAL_SECONDS = 3600.0
MAX_SEED = 2**63 - 1  # numpy's SeedSequence takes any integer >= 0; a seed fits one int64 (a JSON number, a CSV cell)
MAX_GOALS = 12
MAX_STUDY_TRIALS = 1_000_000
# A population is checked subject by subject where its draws are not bounded within the declared ranges
# (plant/humans/population.py), about 0.7 ms a subject: 10,000 subjects check in seconds, 100,000 took a minute.
MAX_SUBJECTS = 10_000
# A study checks every sweep point's charts (loaded with its overrides and compiled, for every role) before its first
# trial, about 15 ms a point and role: 200 points of the paper's three roles check in about 10 s.
MAX_SWEEP_POINTS = 200

TEXT = Str("free text", max_length=20_000)
LABEL = Str("a name", max_length=200)
STUDY_NAME = r"^[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}$"  # a folder's name under out/, never a path
PATH = Str("a name or a path", max_length=4096)
SEED = Int("an integer: every random draw derives from it", minimum=0, maximum=MAX_SEED)
CHARTS = ListOf("folders where a chart given by name is looked for, after this file's own and before "
                "PROACTIVE_CHARTS and the shipped behaviours (relative to this file)", PATH, max_items=100,
                nullable=True)
OVERRIDES = Map("chart parameters: `chart.parameter` by the chart that declares it (common.F_C, kcg.kcg_odds), or "
                "a bare `parameter` of the trial's own chart", extra=Free("a parameter value"), key_pattern=DOTTED, nullable=True)

GOALS = Map("goal layout (paper: 0.5 m, -40/0/40 deg, 0.05 m)", {
    "distance": Num("distance of every goal from the start", unit="m", above=0.0, maximum=10.0),
    "angles_deg": ListOf("direction of each goal from the task x axis; goal i is g{i+1}",
                         Num(unit="deg", minimum=-180.0, maximum=180.0), min_items=1, max_items=MAX_GOALS),
    "site_radius": Num("the tray is on a goal within this distance of it", unit="m", above=0.0, maximum=1.0),
}, nullable=True)

# A tray two people carry by its ends: at least 5 cm long and wide, at least 100 g (the paper's is 61 x 31 cm,
# 2.1 kg); a body of 1e-300 kg made the grip's forces non-finite, a tray of 1e-300 m held neither grip nor handle.
_TRAY_BOUNDS = {  # field -> (unit, minimum, above, maximum)
    "length": ("m", 0.05, None, 10.0), "width": ("m", 0.05, None, 10.0), "mass": ("kg", 0.1, None, 1000.0),
    "grip_offset": ("m", 0.0, None, 5.0), "handle_offset": ("m", 0.0, None, 5.0),
    "sensor_rate": ("Hz", None, 0.0, 10_000.0), "sensor_noise": ("N", 0.0, None, 1000.0),
    "sensor_torque_noise": ("N m", 0.0, None, 100.0),
}
assert set(_TRAY_BOUNDS) == set(TrayParams.__dataclass_fields__), "declare every tray parameter"
TRAY = Map("the pymunk tray (paper: 0.61 x 0.31 m, 2.1 kg)", {
    name: Num(unit=unit, minimum=lo, above=above, maximum=hi) for name, (unit, lo, above, hi) in _TRAY_BOUNDS.items()
}, nullable=True)

UR_PLANT = Map("a UR e-Series arm through ur_rtde", {
    "kind": Str(enum=("ur",)),
    "hardware": PATH,
    "host": Str("the robot's address (overrides the hardware config's robot.host)", max_length=255),
    "overrides": Map("hardware-config keys by dotted path", extra=Free(), key_pattern=rf"{NAME}(\.{NAME})*",
                     nullable=True),
    "limits": Map("the trial's own limits, within the hardware config's", {
        "speed": Num(unit="m/s", above=0.0, maximum=10.0),
        "acceleration": Num(unit="m/s^2", above=0.0, maximum=1000.0),
        "yaw_rate": Num(unit="rad/s", above=0.0, maximum=100.0),
    }, nullable=True),
})
PLANT = Tagged("the plant: `sim` (the pymunk tray) or `ur` (the robot, only when a config says so)", kinds={
    "sim": Map("the pymunk tray world", {"kind": Str(enum=("sim",)), "tray": TRAY}),
    "ur": UR_PLANT,
}, default="sim", nullable=True)


def _human_parameter(name: str) -> Num:
    d = DECLARED[name]
    return Num(d.doc, unit=d.unit, maximum=d.high, **({"above": d.low} if d.low_open else {"minimum": d.low}))


HUMAN_PARAMETERS = Map("the subject's parameters, replacing the population's draws",
                       {name: _human_parameter(name) for name in DECLARED}, nullable=True)
SUBJECT = AnyOf("a subject of the population (0, 1, ...) or its typical member",
                (Int(minimum=0, maximum=MAX_SUBJECTS - 1), Str(enum=("typical",))))
PARTNER = Tagged("who holds the other end", kinds={
    "human": Map("a simulated human", {
        "kind": Str(enum=("human",)),
        "commitment": Str("how firmly it holds to its goal", enum=COMMITMENTS),
        "goal": Goal("its goal", nullable=True),
        "population": PATH,
        "subject": SUBJECT,
        "parameters": HUMAN_PARAMETERS,
        "restart": Bool("a hard human stops and restarts in a standoff (the population's restart_* parameters); "
                        "default false: it pushes on"),
    }, required=("commitment",)),
    "scripted": Map("a force profile toward a goal", {
        "kind": Str(enum=("scripted",)),
        "goal": Goal(),
        "profile": ListOf("[t_s, force_N] points, linearly interpolated",
                          ListOf(item=Num(minimum=0.0, maximum=1e6), min_items=2, max_items=2),
                          min_items=1, max_items=10_000),
    }, required=("goal", "profile")),
    "none": Map("nobody: the robot alone", {"kind": Str(enum=("none",))}),
}, nullable=True)
LIMITS = Map("the trial's limits", {
    "duration": Num("the trial's time limit", unit="s", above=0.0, maximum=MAX_TRIAL_SECONDS),
}, nullable=True)

TRIAL = Map("a trial: one behaviour against one partner on one plant", {
    "trial": LABEL,
    "doc": TEXT,
    "behaviour": Str("a chart by name (the shipped kcg, follower, hard, soft, or one along `charts:`) or a path to "
                     "a chart", max_length=4096),
    "charts": CHARTS,
    "robot_goal": Goal("the robot's goal (binds the chart's robot_goal parameter)", nullable=True),
    "overrides": OVERRIDES,
    "goals": GOALS,
    "plant": PLANT,
    "partner": PARTNER,
    "seed": SEED,
    "limits": LIMITS,
}, required=("behaviour",))

COUNT = Int(minimum=0, maximum=MAX_STUDY_TRIALS)
REFERENCE_ROLE = Map("one robot role's published numbers; only those given are shown", {
    "trials": COUNT, "success": COUNT, "failure": COUNT, "abort": COUNT, "stalemate": COUNT,
    "causes": Map("failure cause -> trials", extra=COUNT, nullable=True),
    "dwell_s": Map("tag -> mean seconds per trial in the states carrying it", extra=Num(unit="s", minimum=0.0,
                                                                                        maximum=MAX_TRIAL_SECONDS),
                   key_pattern=NAME, nullable=True),
    "episode_s": Map("tag -> mean seconds per episode of it (time in the tag over the times it became active)",
                     extra=Num(unit="s", minimum=0.0, maximum=MAX_TRIAL_SECONDS), key_pattern=NAME, nullable=True),
    "switches": Num("mean agreement <-> disagreement switches per trial", minimum=0.0, maximum=1e6),
    "switch_counts": Map("trials that made 0, 1, 2 and 3 or more switches, as the reference states or implies",
                         fields={"0": COUNT, "1": COUNT, "2": COUNT, "3+": COUNT,
                                 "source": Provenance("the sentence that states or implies them")},
                         required=("source",), nullable=True),
    "hard_humans_at_least": Map("how many of the role's trials the reference's text implies had a hard human",
                                fields={"count": COUNT, "source": Provenance("the sentence that implies it")},
                                required=("count", "source"), nullable=True),
    "goals_differ": Map("the human's commitment -> trials with different goals and whose goal won", fields={
        c: Map(fields={"trials": COUNT, "robot_goal": COUNT, "human_goal": COUNT}, required=("trials",))
        for c in COMMITMENTS}, nullable=True),
})
REFERENCE = Map("published numbers shown beside the study's (e.g. a paper's table)", {
    "label": Str("what the column is called, e.g. paper", max_length=100),
    "doc": TEXT,
    "roles": Map("robot role -> its numbers", extra=REFERENCE_ROLE, key_pattern=NAME, nullable=True),
    "intent_accuracy": Num("the intent recogniser's accuracy", minimum=0.0, maximum=1.0),
}, nullable=True)

SOURCES = Map("where the config's own numbers come from: a dotted key of this file (trial.limits.duration) -> its "
              "source; a report lists those that are assumptions", extra=Provenance("where the value comes from"),
              key_pattern=rf"{NAME}(\.({NAME}|[0-9]+)){{0,7}}", nullable=True)

STUDY = Map("a study: a population, role assignments, repeats and sweeps, expanded into trials", {
    "study": Str("the study's name, which names its output folder: letters, digits, _ . -, not first a dot or "
                 "a dash, at most 64", pattern=STUDY_NAME, max_length=64),
    "doc": TEXT,
    "population": PATH,
    "subjects": Int("how many subjects take part", minimum=1, maximum=MAX_SUBJECTS),
    "trials_per_subject": Int("trials each subject performs", minimum=1, maximum=MAX_STUDY_TRIALS),
    "seed": SEED,
    "roles": ListOf("how many trials each pairing gets", Map(fields={
        "robot": Str("a robot role: a key of `behaviours`, or a chart's name", pattern=NAME, max_length=200),
        "human": Str("the human's commitment", enum=COMMITMENTS),
        "trials": Int(minimum=0, maximum=MAX_STUDY_TRIALS),
        "different_goals": Num("probability that the goals differ", minimum=0.0, maximum=1.0),
        "source": Provenance("where this pairing's count comes from"),
    }, required=("robot", "human", "trials")), min_items=1, max_items=1000),
    "different_goals": Num("default probability that the robot's and the human's goals differ", minimum=0.0,
                           maximum=1.0),
    "behaviours": Map("robot role (a name of the study's choosing) -> its chart (a name or a path); the report "
                      "lists the roles in this order", extra=PATH, key_pattern=NAME, nullable=True),
    "charts": CHARTS,
    "overrides": OVERRIDES,
    "trial": Map("what every trial shares", {"goals": GOALS, "plant": PLANT, "limits": LIMITS}, nullable=True),
    "sweep": Map("parameter -> values; the study runs once per point of the grid",
                 extra=ListOf(item=Free(), min_items=1, max_items=MAX_SWEEP_POINTS), key_pattern=DOTTED,
                 nullable=True),
    "examples": ListOf("trial ids to re-run with a recording for the report's figures",
                       Str(pattern=r"[0-9]{2,}-[0-9]{3,}", max_length=20), max_items=100, nullable=True),
    "reference": REFERENCE,
    "restart": Bool("every simulated hard human stops and restarts in a standoff (plant/humans/restart.py, the "
                    "population's restart_* parameters); default false: they push on"),
    "sources": SOURCES,
    "practice": Int("practice trials each subject runs first on the robot, recorded but not counted (a simulated "
                    "study runs none: its partners do not learn)", minimum=0, maximum=100),
}, required=("population", "trials_per_subject", "roles"))


def _entry(name: str) -> Tagged:
    d = DECLARED[name]
    value = Num(unit=d.unit)
    common = {"unit": Str(f"must be {d.unit!r}", enum=(d.unit,)), "source": Provenance("where the value comes from")}
    bounds = {"low": value, "high": value}

    def dist(name_, **keys):
        return Map(fields={"dist": Str(enum=(name_,)), **common, **keys}, required=("unit", "source", *keys))

    return Tagged(d.doc, tag="dist", kinds={
        "fixed": dist("fixed", value=value),
        "uniform": dist("uniform", low=value, high=value),
        "normal": Map(fields={"dist": Str(enum=("normal",)), **common, "mean": value, "sd": Num(minimum=0.0), **bounds},
                      required=("unit", "source", "mean", "sd")),
        "lognormal": Map(fields={"dist": Str(enum=("lognormal",)), **common, "median": Num(above=0.0),
                                 "gsd": Num(minimum=1.0), **bounds}, required=("unit", "source", "median", "gsd")),
    })


POPULATION = Map("simulated subjects: every parameter a seeded distribution with its unit and source", {
    "population": LABEL,
    "doc": TEXT,
    "seed": SEED,
    "size": Int("how many subjects", minimum=1, maximum=MAX_SUBJECTS),
    "parameters": Map("parameter -> distribution", {name: _entry(name) for name in DECLARED},
                      required=tuple(DECLARED)),
}, required=("seed", "size", "parameters"))


_FACT = Num(unit="s", minimum=0.0, maximum=MAX_TRIAL_SECONDS)
_SOURCE = Provenance("where the figure comes from: a citation (the authors' earlier human-human study, a data set), "
                     "the paper, or an assumption")
BASELINE = Map("the simulated human-human baseline: two simulated subjects carry the tray together", {
    "baseline": LABEL,
    "doc": TEXT,
    "population": PATH,
    "seed": Int("every subject pair, goal draw and trial seed derives from it", minimum=0, maximum=2**32 - 1),
    "trials": Int("trials per pairing", minimum=1, maximum=10_000),
    "duration": Num("time limit of a trial", unit="s", minimum=1.0, maximum=MAX_TRIAL_SECONDS),
    # at most 400: the paper's tray takes 395 N s/m per partner at the 500 Hz step (runtime/baseline/config.py); at
    # 1000 the tray's rotation grew every step until it was not finite
    "body_damping": Num("each partner's resistance to the handle's motion over the ground", unit="N s/m",
                        minimum=0.0, maximum=400.0),
    "goals": GOALS,
    "tray": TRAY,
    "sources": SOURCES,
    "pairings": ListOf("a holds the -x handle, b the +x end", Map(fields={
        "a": Str(enum=COMMITMENTS), "b": Str(enum=COMMITMENTS),
        "goals": Str("whether two partners with goals share one", enum=("different", "same")),
    }, required=("a", "b")), min_items=1, max_items=100),
    "human_human": Map("the human-human figures the dyads are set beside", {
        "duration_s": Map(fields={"low": _FACT, "median": _FACT, "high": _FACT, "source": _SOURCE},
                          required=("low", "median", "high", "source")),
        "decision_s": Map(fields={"low": _FACT, "high": _FACT, "source": _SOURCE}, required=("low", "high", "source")),
        "conflict_s": Map(fields={"median": _FACT, "source": _SOURCE}, required=("median", "source")),
    }, required=("duration_s", "decision_s", "conflict_s")),
}, required=("population", "seed", "trials", "duration", "body_damping", "goals", "pairings", "human_human"))

_RANGE = ListOf("[low, high], drawn uniformly per trial", Num(minimum=0.0, maximum=1e4), min_items=2, max_items=2)
PROTOCOL = Map("the intent recogniser's data-collection protocol (runtime/intent/protocol.py)", {
    "protocol": LABEL,
    "doc": TEXT,
    "seed": SEED,
    "goals": GOALS,
    "plant": Tagged("the simulated tray: the recogniser's data are collected in simulation",
                    kinds={"sim": PLANT.kinds["sim"]}, default="sim", nullable=True),
    # at least a second: the trials are to record a subject's action phase (the human-human trials of the authors'
    # earlier study, Rysbek et al. 2023, which the paper cites for its task, took 7.9-13.8 s)
    "duration": Num("time limit of every trial", unit="s", minimum=1.0, maximum=MAX_TRIAL_SECONDS),
    "partner": Tagged("the partner of every trial; its goal is set per trial", kinds={
        "human": Map("a simulated subject moving the tray to its goal", {
            "kind": Str(enum=("human",)),
            "commitment": Str("hard or soft: a subject with a goal of its own", enum=("hard", "soft")),
            "population": PATH,
            "parameters": HUMAN_PARAMETERS,
        }, required=("commitment",)),
        "scripted": Map("a force profile toward the trial's goal", {
            "kind": Str(enum=("scripted",)), "force": _RANGE, "onset": _RANGE, "ramp": _RANGE,
        }, required=("force", "onset", "ramp")),
    }),
    "subjects": ListOf("population subjects (0, 1, ...) for a human partner, labels for a scripted one",
                       AnyOf(options=(Int(minimum=0, maximum=MAX_SUBJECTS - 1), LABEL)), min_items=1, max_items=1000),
    "passive": Map("the training trials", {
        "behaviour": PATH, "trials_per_subject": Int(minimum=1, maximum=10_000),
        "test_per_subject": Int(minimum=0, maximum=10_000)}, required=("trials_per_subject",)),
    "active": Map("trials with the robot pushing", {"behaviour": PATH, "repeats": Int(minimum=0, maximum=1000)},
                  nullable=True),
    "annotation": Map("the action phase", {
        "start_event": Str("a partner event name", enum=EVENTS, nullable=True),
        "action_force": Num(unit="N", above=0.0, maximum=1000.0),
        "action_min_time": Num(unit="s", minimum=0.0, maximum=MAX_TRIAL_SECONDS)}, nullable=True),
    "training": Map("LDA settings", {
        "solver": Str(enum=("svd", "eigen")),
        "shrinkage": AnyOf(options=(Num(minimum=0.0, maximum=1.0), Str(enum=("auto", "ledoit-wolf-ess"))),
                           nullable=True),
        "standardize": Bool(), "tol": Num(above=0.0, maximum=1.0)}, nullable=True),
    "evaluation": Map("how recognition is scored", {
        "stable_time": Num(unit="s", minimum=0.0, maximum=MAX_TRIAL_SECONDS)}, nullable=True),
}, required=("seed", "partner", "subjects", "passive"))

from .property_schema import declare as _declare_properties  # noqa: E402 - declared with the parts above

PROPERTIES = _declare_properties(goals=GOALS, tray_bounds=_TRAY_BOUNDS, subject=SUBJECT, path=PATH, text=TEXT,
                                 dotted=DOTTED, name=NAME, max_seed=MAX_SEED, max_trial_seconds=MAX_TRIAL_SECONDS)

KINDS: dict[str, tuple[Field, str]] = {  # kind -> (declaration, title)
    "trial": (TRIAL, "proactive trial config"),
    "study": (STUDY, "proactive study config"),
    "population": (POPULATION, "proactive population of simulated subjects"),
    "hardware": (HARDWARE, "proactive UR hardware config"),
    "properties": (PROPERTIES, "proactive properties of a behaviour, for proactive verify"),
    "baseline": (BASELINE, "proactive human-human baseline config"),
}


def schema_of(kind: str) -> dict:
    declared, title = KINDS[kind]
    return json_schema(declared, title, declared.doc)


def schema_text(kind: str) -> str:
    return json.dumps(schema_of(kind), indent=1, sort_keys=False) + "\n"


def shipped_schema(kind: str) -> Path:
    """Where the shipped JSON Schema of `kind` is (the one `# yaml-language-server: $schema=` names)."""
    return specs_dir() / "schemas" / f"{kind}.json"


def kind_of(tree) -> str | None:
    """Which kind a parsed config is, from its top-level keys (None when it cannot tell)."""
    if not isinstance(tree, dict):
        return None
    keys = set(tree)
    if "$schema" in keys:
        return "JSON schema"
    if "coef" in keys:
        return "intent model"
    if "statechart" in keys:
        return "chart"
    if "properties" in keys:
        return "properties"
    if keys & {"study", "roles"}:
        return "study"
    if "protocol" in keys:
        return "protocol"
    if keys & {"baseline", "pairings"}:
        return "baseline"
    if {"size", "parameters"} <= keys:
        return "population"
    if "robot" in keys:
        return "hardware"
    if keys & {"trial", "behaviour"}:
        return "trial"
    return None
