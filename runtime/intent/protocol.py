"""The data-collection protocol (`specs/intent/train.yaml`): read, check, and plan its trials.

The paper's protocol: subjects each move the tray to one goal per trial while the robot follows
passively; goals uniform; a train/test split by trial. Here every trial is a normal trial config
(behaviour, goals, plant, partner, seed, time limit) generated from the protocol and saved with
the dataset, so any of them can be re-run alone with `proactive run`.

Plan (all draws from `seed`, in a fixed order):
- passive: per subject, `trials_per_subject` trials, each goal equally often, in a shuffled
  order; of each goal's trials the last `test_per_subject / n_goals` are test trials;
- active: per subject and `repeats`, one trial for every (human goal, robot goal) pair, the robot
  pushing with the `active` behaviour toward its goal (same goal and conflicting goals alike).
"""

from __future__ import annotations

import copy
import difflib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from proactive_hri.plant.goals import GoalLayout
from proactive_hri.config import fields
from proactive_hri.config.source import LocDict, LocList, SourceError, Where, load_yaml

PROTOCOL_KEYS = {
    "protocol": "a name for the protocol (the dataset's name)",
    "doc": "free text",
    "seed": "an integer >= 0: every trial's seed and the goal order derive from it",
    "goals": "goal layout: distance, angles_deg, site_radius (as in a trial config)",
    "plant": "the plant of every trial (as in a trial config)",
    "duration": "time limit of every trial, s",
    "partner": "the partner of every trial; `goal` is set per trial (kind: human or scripted)",
    "subjects": "list of subjects: population subject indices for a human partner, labels for a scripted one",
    "passive": "the training trials: behaviour, trials_per_subject, test_per_subject",
    "active": "trials with the robot pushing: behaviour, repeats (0 for none)",
    "annotation": "action phase: start_event (a partner event name or null), action_force (N), action_min_time (s)",
    "training": "LDA settings: solver (svd or eigen), shrinkage (eigen only: a number, auto, or ledoit-wolf-ess), standardize, tol",
    "evaluation": "stable_time (s): how long a correct label must hold to count as recognised",
}
SECTION_KEYS = {
    "passive": {"behaviour", "trials_per_subject", "test_per_subject"},
    "active": {"behaviour", "repeats"},
    "annotation": {"action_force", "action_min_time", "start_event"},
    "training": {"solver", "shrinkage", "standardize", "tol"},
    "evaluation": {"stable_time"},
}
SCRIPTED_RANGES = ("force", "onset", "ramp")  # scripted partner: [low, high] drawn uniformly per trial


class ProtocolError(SourceError):
    """A protocol file that cannot be used."""


class ProtocolErrors(fields.SourceErrors, ProtocolError):
    """Every problem of a protocol file, one line each."""


@dataclass(frozen=True)
class PlannedTrial:
    name: str
    split: str  # train, test, active
    subject: object
    goal: int  # the human's goal: the label
    robot_goal: int | None  # the robot's goal in active trials
    seed: int
    behaviour: Path
    partner: dict

    def trial_config(self, protocol: "Protocol") -> dict:
        """The trial config, as the mapping a trial file holds."""
        config = {
            "trial": self.name,
            "doc": f"intent protocol {protocol.name}: {self.split} trial, subject {self.subject}, human goal g{self.goal + 1}",
            "behaviour": str(self.behaviour),
            "goals": copy.deepcopy(protocol.goals),
            "plant": copy.deepcopy(protocol.plant),
            "partner": copy.deepcopy(self.partner),
            "seed": self.seed,
            "limits": {"duration": protocol.duration},
        }
        if self.robot_goal is not None:
            config["robot_goal"] = f"g{self.robot_goal + 1}"
        return config


@dataclass
class Protocol:
    path: Path
    raw: dict
    name: str
    seed: int
    goals: dict
    plant: dict
    duration: float
    partner: dict
    subjects: list
    passive: dict
    active: dict
    annotation: dict
    training: dict
    evaluation: dict
    population_path: Path | None = None
    n_goals: int = field(default=3)

    def plain(self) -> dict:
        """The protocol as plain data (saved with the dataset and the model)."""
        return _plain(self.raw)


def _plain(value):
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value


def _where(node, key) -> Where | None:
    return node.at(key) if isinstance(node, LocDict) else getattr(node, "where", None)


def _check_keys(node, allowed, context, where):
    if not isinstance(node, dict):
        raise ProtocolError(f"{context} must be a mapping, got {node!r}", where, key=context)
    for key in node:
        if key not in allowed:
            close = difflib.get_close_matches(str(key), sorted(allowed), n=1)
            hint = f"did you mean {close[0]!r}?" if close else f"expected one of: {', '.join(sorted(allowed))}"
            raise ProtocolError(f"unknown key {key!r} in {context}", _where(node, key), key=str(key), hint=hint)


def _number(node, key, context, *, integer=False, low=None, low_open=False, default=None):
    if key not in node:
        if default is not None:
            return default
        raise ProtocolError(f"{context}: missing key {key!r}", getattr(node, "where", None), key=key)
    value = node[key]
    ok = isinstance(value, int if integer else (int, float)) and not isinstance(value, bool)
    if ok and low is not None:
        ok = value > low if low_open else value >= low
    if not ok:
        kind = "an integer" if integer else "a number"
        bound = f" {'>' if low_open else '>='} {low}" if low is not None else ""
        raise ProtocolError(f"{context}.{key} must be {kind}{bound}, got {value!r}", _where(node, key), key=key)
    return value


def _check_subjects(subjects, population: str, path: Path, where, partner) -> None:
    """A human partner's subjects are the population's, and each with the protocol's `parameters` is a
    subject the plant accepts: else its trials would fail one by one, located in the generated files."""
    from proactive_hri.plant.humans import HumanConfigError  # the partner model only for human subjects
    from proactive_hri.plant.humans.factory import human_params

    from ..partner_files import load_population  # the one population reader (partner_files imports the runtime's schemas)

    try:
        loaded = load_population(population, path.parent, where, "partner.population")
    except SourceError as exc:
        raise ProtocolError(exc.message, exc.where or where, key="partner.population") from None
    size = loaded.size
    problems = [ProtocolError(f"subjects[{i}]: a human partner's subject is a subject of its population (0 to "
                              f"{size - 1}), got {s!r}", subjects.at(i) if isinstance(subjects, LocList) else where,
                              key=f"subjects[{i}]")
                for i, s in enumerate(subjects) if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s < size]
    if problems:
        raise ProtocolErrors(problems)
    parameters = partner.get("parameters") or {}
    for i, subject in enumerate(subjects):
        try:
            human_params({"population": loaded, "subject": subject, "parameters": parameters})
        except HumanConfigError as exc:
            name = str(exc.key or "").rsplit(".", 1)[-1]
            at = _where(parameters, name) if name in parameters else exc.where or where
            raise ProtocolError(f"subject {subject}: {exc.message}", at, key=f"partner.{exc.key}") from None


def load_protocol(path: str | Path) -> Protocol:
    path = Path(path)
    raw = load_yaml(path)
    if not isinstance(raw, LocDict):
        raise ProtocolError("a protocol file is a mapping of keys to values", Where(str(path), 1, 1))
    from ..schemas import PROTOCOL  # every key, type and bound, each problem at its own line

    problems = fields.check(PROTOCOL, raw)
    if problems:
        raise ProtocolErrors(problems)
    _check_keys(raw, PROTOCOL_KEYS, "the protocol", raw.where)
    for key in ("seed", "partner", "subjects", "passive"):
        if key not in raw:
            raise ProtocolError(f"missing key {key!r}", raw.where, key=key, hint=PROTOCOL_KEYS[key])
    sections = {}
    for name, allowed in SECTION_KEYS.items():
        node = raw.get(name) or LocDict()
        _check_keys(node, allowed, name, _where(raw, name))
        sections[name] = node
    goals = dict(raw.get("goals") or {})

    try:
        layout = GoalLayout(**{k: (tuple(v) if k == "angles_deg" else v) for k, v in goals.items()})
    except (TypeError, ValueError) as exc:
        raise ProtocolError(str(exc), _where(raw, "goals"), key="goals") from None
    n_goals = len(layout.positions)

    subjects = raw["subjects"]
    if not isinstance(subjects, list) or not subjects:
        raise ProtocolError("subjects must be a non-empty list", _where(raw, "subjects"), key="subjects")
    partner = raw["partner"]
    if not isinstance(partner, dict):
        raise ProtocolError(f"partner must be a mapping, got {partner!r}", _where(raw, "partner"), key="partner")
    if "goal" in partner:
        raise ProtocolError("partner.goal is set per trial by the protocol; remove it", _where(partner, "goal"), key="goal")
    kind = partner.get("kind")
    population_path = None
    if kind == "scripted":
        for key in SCRIPTED_RANGES:
            value = partner.get(key)
            if not (isinstance(value, list) and len(value) == 2 and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
                    and 0 <= value[0] <= value[1]):
                raise ProtocolError(f"partner.{key} must be [low, high] with 0 <= low <= high, got {value!r}",
                                    _where(partner, key), key=key, hint="a scripted partner's values are drawn per trial")
        extra = set(partner) - {"kind", *SCRIPTED_RANGES}
        if extra:
            raise ProtocolError(f"unknown key {sorted(extra)[0]!r} for a scripted partner", _where(partner, sorted(extra)[0]),
                                hint=f"expected: kind, {', '.join(SCRIPTED_RANGES)}")
    elif kind == "human":
        if partner.get("commitment") not in ("hard", "soft"):
            raise ProtocolError(f"partner.commitment must be hard or soft (a subject moving the tray to its goal), got {partner.get('commitment')!r}",
                                _where(partner, "commitment"), key="commitment")
        pop = partner.get("population")
        if pop is not None:
            if not isinstance(pop, str):
                raise ProtocolError("partner.population is the path of a population file", _where(partner, "population"), key="population")
            population_path = (path.parent / pop).resolve()
            if not population_path.is_file():
                raise ProtocolError(f"partner.population: no such file {population_path}", _where(partner, "population"), key="population")
        _check_subjects(raw["subjects"], pop if isinstance(pop, str) else "population", path,
                        _where(partner, "population") if pop is not None else _where(raw, "partner"), partner)
    else:
        raise ProtocolError(f"partner.kind must be human or scripted, got {kind!r}", _where(partner, "kind"), key="kind")

    passive, active = sections["passive"], sections["active"]
    per = _number(passive, "trials_per_subject", "passive", integer=True, low=1)
    test = _number(passive, "test_per_subject", "passive", integer=True, low=0, default=0)
    if per % n_goals or test % n_goals or test >= per:
        raise ProtocolError(
            f"passive: trials_per_subject ({per}) and test_per_subject ({test}) must be multiples of the {n_goals} goals, "
            "with test < trials (goals uniform, a stratified split)", _where(raw, "passive"), key="passive")
    repeats = _number(active, "repeats", "active", integer=True, low=0, default=0)
    behaviours = {}
    for name, node, default in (("passive", passive, "passive.yaml"), ("active", active, "active.yaml")):
        b = node.get("behaviour", default)
        if not isinstance(b, str):
            raise ProtocolError(f"{name}.behaviour must be a path or a behaviour name", _where(node, "behaviour"), key="behaviour")
        try:
            _behaviour_path(path, b)
        except LookupError as exc:
            raise ProtocolError(f"{name}.behaviour: {exc.args[0]}", _where(node, "behaviour"), key="behaviour") from None
        behaviours[name] = b
    annotation = {
        "action_force": float(_number(sections["annotation"], "action_force", "annotation", low=0, low_open=True, default=1.5)),
        "action_min_time": float(_number(sections["annotation"], "action_min_time", "annotation", low=0, default=0.2)),
    }
    start_event = sections["annotation"].get("start_event")
    if start_event is not None and not isinstance(start_event, str):
        raise ProtocolError(f"annotation.start_event must be a partner event name or null, got {start_event!r}",
                            _where(sections["annotation"], "start_event"), key="start_event")
    annotation["start_event"] = start_event
    training = dict(sections["training"])
    training.setdefault("solver", "svd")
    if training["solver"] not in ("svd", "eigen"):
        raise ProtocolError(f"training.solver must be svd or eigen (both give discriminant axes for the plot), got {training['solver']!r}",
                            _where(sections["training"], "solver"), key="solver")
    if training.get("shrinkage") is not None and training["solver"] != "eigen":
        raise ProtocolError("training.shrinkage needs solver: eigen", _where(sections["training"], "shrinkage"), key="shrinkage")
    shrink = training.get("shrinkage")
    number = lambda v: isinstance(v, (int, float)) and not isinstance(v, bool) and 0 <= v <= 1
    if not (shrink is None or shrink in ("auto", "ledoit-wolf-ess") or number(shrink)):
        raise ProtocolError(f"training.shrinkage must be a number in [0, 1], auto or ledoit-wolf-ess, got {shrink!r}",
                            _where(sections["training"], "shrinkage"), key="shrinkage")
    if not isinstance(training.get("standardize", False), bool):
        raise ProtocolError(f"training.standardize must be true or false, got {training['standardize']!r}",
                            _where(sections["training"], "standardize"), key="standardize")
    training["tol"] = float(_number(sections["training"], "tol", "training", low=0, low_open=True, default=1e-4))
    evaluation = {"stable_time": float(_number(sections["evaluation"], "stable_time", "evaluation", low=0, default=0.2))}
    seed = _number(raw, "seed", "the protocol", integer=True, low=0)
    duration = float(_number(raw, "duration", "the protocol", low=0, low_open=True, default=20.0))
    return Protocol(
        path=path, raw=raw, name=str(raw.get("protocol", path.stem)), seed=seed, goals=_plain(goals),
        plant=_plain(raw.get("plant") or {"kind": "sim"}), duration=duration, partner=_plain(partner),
        subjects=list(_plain(subjects)), passive={"behaviour": behaviours["passive"], "trials_per_subject": per, "test_per_subject": test},
        active={"behaviour": behaviours["active"], "repeats": repeats}, annotation=annotation, training=training,
        evaluation=evaluation, population_path=population_path, n_goals=n_goals,
    )


def _behaviour_path(protocol_path: Path, name: str) -> Path:
    from ..config import resolve_behaviour  # the one chart resolver: the protocol's folder, then the search path

    return resolve_behaviour(name, protocol_path.parent).resolve()


def _partner(protocol: Protocol, subject, goal: int, rng) -> dict:
    base = copy.deepcopy(protocol.partner)
    if base["kind"] == "scripted":
        force, onset, ramp = (float(rng.uniform(*base[k])) for k in SCRIPTED_RANGES)
        profile = [[0.0, 0.0], [round(onset, 4), 0.0], [round(onset + ramp, 4), round(force, 4)], [1.0e4, round(force, 4)]]
        return {"kind": "scripted", "goal": f"g{goal + 1}", "profile": profile}
    base["goal"] = f"g{goal + 1}"
    if protocol.population_path is not None:
        base["population"] = str(protocol.population_path)
        base["subject"] = subject
    return base


def plan(protocol: Protocol) -> list[PlannedTrial]:
    """Every trial of the protocol, in the order they are run; the same plan for the same seed."""
    rng = np.random.default_rng(protocol.seed)
    n = protocol.n_goals
    trials: list[PlannedTrial] = []
    passive_b = _behaviour_path(protocol.path, protocol.passive["behaviour"])
    active_b = _behaviour_path(protocol.path, protocol.active["behaviour"])
    per, test = protocol.passive["trials_per_subject"], protocol.passive["test_per_subject"]
    for s_index, subject in enumerate(protocol.subjects):
        goals = [g for g in range(n) for _ in range(per // n)]
        order = [goals[i] for i in rng.permutation(len(goals))]
        seen = {g: 0 for g in range(n)}
        for j, goal in enumerate(order):
            seen[goal] += 1
            split = "test" if seen[goal] > (per - test) // n else "train"
            seed = int(rng.integers(0, 2**31 - 1))
            trials.append(PlannedTrial(f"s{s_index}_passive_{j:02d}", split, subject, goal, None, seed, passive_b,
                                       _partner(protocol, subject, goal, rng)))
        for r in range(protocol.active["repeats"]):
            for goal in range(n):
                for robot_goal in range(n):
                    seed = int(rng.integers(0, 2**31 - 1))
                    trials.append(PlannedTrial(f"s{s_index}_active_{r}_h{goal + 1}_r{robot_goal + 1}", "active", subject, goal,
                                               robot_goal, seed, active_b, _partner(protocol, subject, goal, rng)))
    return trials
