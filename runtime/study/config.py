"""Study configs: a population, role assignments, repeats and sweeps, expanded into trials.

A robot role is a name of the study's choosing, mapped by `behaviours:` to a chart (a name or a
path); a role `behaviours:` does not map is the chart of that name. A role whose chart declares
a `robot_goal` parameter gets a robot goal drawn for every trial; the others get none.

The expansion is a pure function of the config: the same file and seed give the same list of
trials, each with its own seed derived from the study seed and the trial's index, so results do
not depend on the executor, the worker count or the order trials finish in.
"""

from __future__ import annotations

import hashlib
import itertools
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

import numpy as np

from proactive_hri import statecharts
from proactive_hri.config.source import LocDict, Where, parse_yaml, read_source

from proactive_hri.config import fields
from proactive_hri.config.wording import counted
from proactive_hri.statecharts.language import COMMITMENTS

from ..charts import chart_files
from ..config import ConfigError, chart_search, copy_located, resolve_behaviour, unknown_key_error
from ..partner_files import load_population
from .rests_on import check_sources_named
from ..schemas import MAX_STUDY_TRIALS, MAX_SWEEP_POINTS, STUDY, STUDY_NAME

@dataclass(frozen=True)
class Task:
    """One trial of a study, everything a worker needs to run it."""

    id: str
    grid: int
    index: int
    subject: int
    robot_role: str
    human: str
    robot_goal: str | None
    human_goal: str | None
    seed: int
    overrides: tuple = ()  # sweep point: ((dotted key, value), ...)

    def to_dict(self) -> dict:
        return {
            "id": self.id, "grid": self.grid, "index": self.index, "subject": self.subject,
            "robot_role": self.robot_role, "human": self.human, "robot_goal": self.robot_goal,
            "human_goal": self.human_goal, "seed": self.seed, "sweep": dict(self.overrides),
        }


@dataclass
class StudyConfig:
    path: Path
    text: str  # the file itself: workers parse it again, so they need no shared filesystem
    raw: LocDict
    name: str
    population: str
    subjects: int
    trials_per_subject: int
    seed: int
    roles: list[dict]
    different_goals: float
    behaviours: dict[str, str]  # robot role -> chart (name or path), in the report's order
    overrides: dict
    trial: LocDict
    sweep: list[tuple[str, list]] = field(default_factory=list)
    examples: list[str] = field(default_factory=list)
    charts: dict[str, set] = field(default_factory=dict)  # robot role -> names of the charts its behaviour is made of
    takes_goal: dict[str, bool] = field(default_factory=dict)  # robot role -> its chart has a robot_goal to bind
    success_goals: dict[str, dict] = field(default_factory=dict)  # robot role -> commitment -> where a success may end
    reference: dict = field(default_factory=dict)  # published numbers to show beside the study's (`reference:`)
    search: tuple = ()  # where charts given by name are looked for after the study's folder (runtime/charts.py)
    practice: int = 0  # practice trials per subject on the robot (`practice_tasks`); none in simulation
    restart: bool = False  # hard humans stop and restart in a standoff (`restart:`, plant/humans/restart.py)
    _tasks: list | None = field(default=None, init=False, repr=False, compare=False)  # `tasks`, once planned
    _planner: Iterator | None = field(default=None, init=False, repr=False, compare=False)  # `_plan`, as far as read
    _planned: list = field(default_factory=list, init=False, repr=False, compare=False)
    _seeds: list = field(default_factory=list, init=False, repr=False, compare=False)
    _grid: list | None = field(default=None, init=False, repr=False, compare=False)
    _trials: int | None = field(default=None, init=False, repr=False, compare=False)  # per grid point

    def overrides_for(self, role: str, point: tuple = ()) -> LocDict:
        """The overrides that apply to one role's behaviour: unprefixed keys, and keys prefixed by
        a chart that behaviour is made of (`hard.agree_hold` does not reach the soft chart)."""
        known = set().union(*self.charts.values()) if self.charts else set()
        mine = self.charts.get(role, set())
        located = self.raw.get("overrides") if isinstance(self.raw.get("overrides"), LocDict) else None
        out = LocDict()
        out.where = located.where if located is not None else self.raw.where
        out.key_where = {}
        for key, value in [*self.overrides.items(), *point]:
            prefix = str(key).split(".", 1)[0]
            if "." in str(key) and prefix in known and prefix not in mine:
                continue
            out[key] = value
            if located is not None and key in located.key_where:
                out.key_where[key] = located.key_where[key]
            elif "sweep" in self.raw and key in self.raw["sweep"]:
                out.key_where[key] = self.raw["sweep"].at(key)
        return out

    @property
    def digest(self) -> str:
        """Identifies the study's content (resume refuses results from a different config)."""
        return hashlib.sha256(self.text.encode()).hexdigest()[:16]

    def dependency_files(self) -> list[Path]:
        """Every file the study's rows depend on besides the study file itself, resolved, in a fixed
        order: the charts of each behaviour a role uses (the files the loader read, through `uses`
        and `include`), the population, the intent model (if a behaviour uses the LDA) and, on a
        UR plant, the hardware config."""
        from ..intent.factory import DEFAULT_MODEL
        from ..partner_files import population_path

        files, lda = [], False
        for role in sorted({r["robot"] for r in self.roles if r["trials"] > 0}):
            path = resolve_behaviour(str(self.behaviours[role]), self.path.parent, self.search)
            for point in self.grid():
                spec = statecharts.load(path, overrides=self.overrides_for(role, point), require_bound=False,
                                        search=self.search)
                files += chart_files(spec)
                lda |= spec.parameters.get("intent_lda", True) is not False
        files.append(population_path(self.population, self.path.parent))
        if lda:
            files.append(DEFAULT_MODEL)
        plant = self.trial.get("plant") or {}
        if isinstance(plant, dict) and plant.get("kind") == "ur":
            from proactive_hri.plant.ur.factory import DEFAULT_HARDWARE, hardware_path  # the UR's modules only for a UR

            files.append(hardware_path(str(plant.get("hardware") or DEFAULT_HARDWARE)))
        return list(dict.fromkeys(Path(f).resolve() for f in files))

    def grid(self) -> list[tuple]:
        """Sweep points: each a tuple of (dotted key, value); one empty point without a sweep."""
        if not self.sweep:
            return [()]
        if self._grid is None:  # asked for once per row checked
            keys = [k for k, _ in self.sweep]
            self._grid = [tuple(zip(keys, values)) for values in itertools.product(*(v for _, v in self.sweep))]
        return list(self._grid)

    def tasks(self) -> list[Task]:
        """Every trial of the study, in a fixed order (`iter_tasks`, all of it, kept)."""
        if self._tasks is None:
            self._tasks = list(self.iter_tasks())
        return self._tasks

    def trial_count(self) -> int:
        return sum(r["trials"] for r in self.roles) * len(self.grid())

    def task_ids(self) -> list[str]:
        """The ids `tasks` gives, in its order, without planning the trials."""
        total = sum(r["trials"] for r in self.roles)
        return [f"{g:02d}-{index:03d}" for g in range(len(self.grid())) for index in range(total)]

    def iter_tasks(self) -> Iterator[Task]:
        """`tasks` one by one, each planned as it is asked for: a million-trial study starts its
        first trials in a second, not after the whole plan."""
        total = sum(r["trials"] for r in self.roles)
        for g, point in enumerate(self.grid()):
            for index in range(total):
                yield self._task(g, point, index)

    def locate(self, trial: str) -> tuple[int, int] | None:
        """(grid point, index) of the trial of that id, or None if the study has none."""
        g, _, index = str(trial).partition("-")
        if not (g.isdigit() and index.isdigit()):
            return None
        g, index = int(g), int(index)
        if f"{g:02d}-{index:03d}" != trial or g >= len(self.grid()) or index >= self._per_point():
            return None
        return g, index

    def _per_point(self) -> int:
        if self._trials is None:
            self._trials = sum(r["trials"] for r in self.roles)
        return self._trials

    def task_by_id(self, trial: str) -> Task | None:
        """The planned trial of that id, or None if the study has none."""
        at = self.locate(trial)
        return None if at is None else self._task(at[0], self.grid()[at[0]], at[1])

    def _task(self, g: int, point: tuple, index: int) -> Task:
        if self._planner is None:
            self._planned, self._planner = [], self._plan()
            self._seeds = trial_seeds(self.seed, sum(r["trials"] for r in self.roles)).tolist()
        while len(self._planned) <= index:
            self._planned.append(next(self._planner))
        subject, robot, human, robot_goal, human_goal = self._planned[index]
        return Task(f"{g:02d}-{index:03d}", g, index, subject, robot, human, robot_goal, human_goal,
                    self._seeds[index], point)

    def _plan(self) -> Iterator[tuple]:
        """(subject, robot role, human, robot goal, human goal) of trial 0, 1, ... of a grid point:
        one random stream, drawn in that order, so the plan does not depend on how far it is read."""
        rng = np.random.default_rng(np.random.SeedSequence([self.seed, 0]))
        slots = [(r["robot"], r["human"], r["different_goals"]) for r in self.roles for _ in range(r["trials"])]
        order = rng.permutation(len(slots))
        goals = self.goal_names()
        for index, slot_index in enumerate(order.tolist()):
            robot, human, p_diff = slots[slot_index]
            subject = index // self.trials_per_subject
            robot_goal = goals[int(rng.integers(len(goals)))] if self.takes_goal[robot] else None
            if human == "none":
                human_goal = None
            elif robot_goal is None:
                human_goal = goals[int(rng.integers(len(goals)))]
            elif rng.random() < p_diff:
                others = [g for g in goals if g != robot_goal]
                human_goal = others[int(rng.integers(len(others)))]
            else:
                human_goal = robot_goal
            yield subject, robot, human, robot_goal, human_goal

    def subject_tasks(self, subject: int) -> list[Task]:
        """Subject `subject`'s planned trials (grid point 0), in the study's order: one session on the robot."""
        per = self.trials_per_subject
        return [self._task(0, self.grid()[0], index) for index in range(subject * per, (subject + 1) * per)]

    def practice_tasks(self, subject: int) -> list[Task]:
        """The subject's `practice` trials, ids `pSS-KKK`: the roles with trials taken in turn, goals and seeds
        drawn as the plan draws them, from a stream of the study's seed and the subject's own, apart from the
        plan's (practice changes no planned trial)."""
        rng = np.random.default_rng(np.random.SeedSequence([self.seed, 1, subject]))
        roles = [r for r in self.roles if r["trials"] > 0]
        goals = self.goal_names()
        tasks = []
        for k in range(self.practice):
            role = roles[k % len(roles)]
            robot_goal = goals[int(rng.integers(len(goals)))] if self.takes_goal[role["robot"]] else None
            if role["human"] == "none":
                human_goal = None
            elif robot_goal is None or rng.random() >= role["different_goals"]:
                human_goal = robot_goal or goals[int(rng.integers(len(goals)))]
            else:
                others = [g for g in goals if g != robot_goal]
                human_goal = others[int(rng.integers(len(others)))]
            seed = int(rng.integers(2 ** 63))
            tasks.append(Task(f"p{subject:02d}-{k:03d}", 0, k, subject, role["robot"], role["human"], robot_goal,
                              human_goal, seed, self.grid()[0]))
        return tasks

    def goal_names(self) -> list[str]:
        goals = self.trial.get("goals") or {}
        return [f"g{i + 1}" for i in range(len(goals.get("angles_deg", (-40, 0, 40))))]

    def trial_raw(self, task: Task) -> LocDict:
        """The trial config of one task, located in the study file."""
        raw = copy_located(self.trial)
        raw["trial"] = f"{self.name}-{task.id}"
        raw["behaviour"] = self.behaviours[task.robot_role]
        if self.raw.get("charts"):
            raw["charts"] = self.raw["charts"]
        if task.robot_goal is not None:
            raw["robot_goal"] = task.robot_goal
        partner = {"kind": "human", "population": self.population, "subject": task.subject,
                   "commitment": task.human}
        if task.human_goal is not None:
            partner["goal"] = task.human_goal
        if self.restart:
            partner["restart"] = True
        raw["partner"] = partner
        raw["seed"] = task.seed
        raw["overrides"] = self.overrides_for(task.robot_role, task.overrides)
        return raw


# numpy's SeedSequence (numpy/random/bit_generator.pyx), its constants and its uint32 arithmetic
_INIT_A, _MULT_A, _INIT_B, _MULT_B = 0x43B0D7E5, 0x931E8875, 0x8B51F9DD, 0x58F38DED
_MIX_MULT_L, _MIX_MULT_R, _XSHIFT, _POOL = 0xCA01F9DD, 0x4973F715, 16, 4


def _words(n: int) -> list[int]:
    """An int >= 0 as SeedSequence reads it: 32-bit words, least significant first ([0] for 0)."""
    out = [n & 0xFFFFFFFF]
    while n >> 32:
        n >>= 32
        out.append(n & 0xFFFFFFFF)
    return out


def trial_seeds(seed: int, count: int) -> np.ndarray:
    """`SeedSequence([seed, 1, i]).generate_state(1)[0]` for i in range(count), all at once: the same
    bits (a test compares them) at a thousandth of the cost, which is what planning a million trials
    spent most of its time on. The hash constant runs the same course for every i, so each step is
    one operation on the array of i."""
    if count - 1 > 0xFFFFFFFF:
        raise ValueError("a trial index beyond 32 bits has more than one word")
    u32 = np.uint32
    with np.errstate(over="ignore"):
        entropy = [u32(w) for w in (*_words(seed), 1)] + [np.arange(count, dtype=np.uint32)]
        const = [u32(_INIT_A)]

        def hashmix(value):
            value = value ^ const[0]
            const[0] = u32(const[0] * u32(_MULT_A))
            value = value * const[0]
            return value ^ (value >> u32(_XSHIFT))

        def mix(x, y):
            result = u32(_MIX_MULT_L) * x - u32(_MIX_MULT_R) * y
            return result ^ (result >> u32(_XSHIFT))

        mixer = [hashmix(entropy[i] if i < len(entropy) else u32(0)) for i in range(_POOL)]
        for src in range(_POOL):
            for dst in range(_POOL):
                if src != dst:
                    mixer[dst] = mix(mixer[dst], hashmix(mixer[src]))
        for src in range(_POOL, len(entropy)):
            for dst in range(_POOL):
                mixer[dst] = mix(mixer[dst], hashmix(entropy[src]))
        value = mixer[0] ^ u32(_INIT_B)
        value = value * u32(u32(_INIT_B) * u32(_MULT_B))
        value = value ^ (value >> u32(_XSHIFT))
    return np.broadcast_to(value, (count,)).astype(np.uint32)


def _fail(message: str, where: Where, key: str, hint: str | None = None):
    raise ConfigError(message, where, key=key, hint=hint)


def load_study_config(path: str | Path) -> StudyConfig:
    return parse_study_config(read_source(path), Path(path))


# Process-wide, by (text, path): a worker process is handed each batch of a study's tasks as the config's text, so
# this is the one place a process keeps the parse (at most a few studies: a process runs one study at a time).
_PARSED: dict[tuple[str, str], StudyConfig] = {}


def parsed_study(text: str, path: str) -> StudyConfig:
    """The study config of `text` (read from `path`), parsed once per process."""
    key = (text, path)
    if key not in _PARSED:
        if len(_PARSED) >= 4:
            _PARSED.clear()
        _PARSED[key] = parse_study_config(text, Path(path))
    return _PARSED[key]


def keep_parsed(config: StudyConfig) -> None:
    """Let `parsed_study` answer with `config` (a study's workers, forked after this, skip parsing it again)."""
    _PARSED[(config.text, str(config.path))] = config


def parse_study_config(text: str, path: Path) -> StudyConfig:
    raw = parse_yaml(text, str(path))
    if not isinstance(raw, LocDict):
        raise ConfigError("a study config must be a mapping of keys to values", Where(str(path), 1, 1))
    fields.require(STUDY, raw)
    population = raw["population"]
    per_subject = raw["trials_per_subject"]
    seed = raw.get("seed", 0)
    default_diff = float(raw.get("different_goals", 2 / 3))

    search = chart_search(raw, path)
    roles = raw["roles"]
    given = raw.get("behaviours") or {}
    behaviours = dict(given)
    for role in roles:
        behaviours.setdefault(role["robot"], role["robot"])  # a role of its own name: that chart
    for role, name in behaviours.items():
        try:
            resolve_behaviour(str(name), path.parent, search)
        except LookupError as exc:
            where = given.at(role) if role in given else next(r.value_at("robot") for r in roles if r["robot"] == role)
            _fail(str(exc.args[0]), where, f"behaviours.{role}" if role in given else "roles")

    parsed_roles = []
    for role in roles:
        p = float(role.get("different_goals", default_diff))
        parsed_roles.append({"robot": role["robot"], "human": role["human"], "trials": role["trials"], "different_goals": p})
    n_goals = len(((raw.get("trial") or {}).get("goals") or {}).get("angles_deg", (-40, 0, 40)))
    for i, (role, parsed) in enumerate(zip(roles, parsed_roles)):  # goals that differ need a second goal to differ to
        if n_goals < 2 and parsed["different_goals"] > 0 and parsed["human"] != "none" and parsed["trials"]:
            own = "different_goals" in role
            _fail(f"different_goals is {parsed['different_goals']!r} but the layout has one goal: no two goals can differ",
                  role.at("different_goals") if own else raw.at("different_goals") if "different_goals" in raw
                  else roles.at(i), f"roles[{i}].different_goals" if own else "different_goals",
                  "set different_goals: 0, or give trial.goals more than one angle")
    total = sum(r["trials"] for r in parsed_roles)
    if total == 0:
        _fail("the roles add up to no trial", raw.at("roles"), "roles")
    if total % per_subject:
        _fail(f"the roles add up to {counted(total, 'trial')}, not a multiple of trials_per_subject = {per_subject}",
              raw.at("roles"), "roles")
    subjects = total // per_subject
    if "subjects" in raw and raw["subjects"] != subjects:
        _fail(f"subjects = {raw['subjects']} but the roles add up to {counted(total, 'trial')} = "
              f"{subjects} x {per_subject}",
              raw.at("subjects"), "subjects")

    _check_population(population, subjects, path, raw.at("population"))
    check_sources_named(raw)

    trial = raw.get("trial") or LocDict()
    if not hasattr(trial, "where"):
        trial.where, trial.key_where = raw.where, {}
    sweep = [(str(key), list(values)) for key, values in (raw.get("sweep") or {}).items()]
    points = math.prod(len(values) for _, values in sweep)
    if points > MAX_SWEEP_POINTS:
        _fail(f"the sweep has {points:,} points, more than {MAX_SWEEP_POINTS}: every point's charts are checked "
              "before the first trial", raw.at("sweep"), "sweep", "sweep fewer values, or split the study")
    if total * points > MAX_STUDY_TRIALS:
        _fail(f"{counted(total, 'trial')} x {counted(points, 'sweep point')} is more than {MAX_STUDY_TRIALS:,} trials",
              raw.at("sweep") if sweep else raw.at("roles"), "sweep" if sweep else "roles")

    name = str(raw.get("study", path.stem))
    if "study" not in raw and not re.fullmatch(STUDY_NAME, name):
        _fail(f"the file's name {name!r} is not a study name (letters, digits, _ . -, not first a dot or a dash, "
              "at most 64): it would name the output folder", raw.where, "study", "name the study with `study: NAME`")
    config = StudyConfig(
        path=path, text=text, raw=raw, name=name, population=population,
        subjects=subjects, trials_per_subject=per_subject, seed=seed, roles=parsed_roles,
        different_goals=default_diff, behaviours=behaviours, overrides=dict(raw.get("overrides") or {}), trial=trial,
        sweep=sweep, examples=list(raw.get("examples") or []), reference=_reference(raw, behaviours),
        search=search, practice=int(raw.get("practice", 0)), restart=bool(raw.get("restart", False)),
    )
    check_behaviours(config)
    for i, role in enumerate(roles):
        if role["trials"] and role["human"] == "none" and not config.takes_goal[role["robot"]]:
            _fail(f"robot role {role['robot']!r} has no robot_goal and the human has no goal: nobody has a goal to lead to",
                  roles.at(i), f"roles[{i}]")
    examples = raw.get("examples") or []
    for i, example in enumerate(examples):
        if config.locate(example) is None:
            _fail(f"examples[{i}]: {example!r} is not a trial of this study (ids run from 00-000 to "
                  f"{len(config.grid()) - 1:02d}-{total - 1:03d})", examples.at(i), f"examples[{i}]")
    return config


def _reference(raw: LocDict, behaviours: dict) -> dict:
    """The `reference:` section (its shape checked by the STUDY schema): its roles must be the study's."""
    reference = raw.get("reference") or {}
    roles = reference.get("roles") or {}
    for role in roles:
        if role not in behaviours:
            raise unknown_key_error(role, behaviours, roles.at(role), "reference.roles")
        _reference_adds_up(roles[role], f"reference.roles.{role}")
    return reference


def _reference_adds_up(numbers: LocDict, key: str) -> None:
    """Published counts that contradict themselves are a typo: no class above the trials, the classes
    together at most the trials, the causes at most the failures, whose goal won at most the trials."""
    def fail(name: str, message: str):
        _fail(f"{key}.{name}: {message}", numbers.at(name), f"{key}.{name}")

    trials = numbers.get("trials")
    classes = [c for c in ("success", "failure", "abort", "stalemate") if c in numbers]
    for name in classes:
        if trials is not None and numbers[name] > trials:
            fail(name, f"{numbers[name]} is more than the role's {counted(trials, 'trial')}")
    if trials is not None and sum(numbers[c] for c in classes) > trials:
        fail(classes[-1], f"{' + '.join(f'{c} {numbers[c]}' for c in classes)} is more than the role's "
                          f"{counted(trials, 'trial')}")
    causes = numbers.get("causes") or {}
    if "failure" in numbers and sum(causes.values()) > numbers["failure"]:
        fail("causes", f"the causes add up to {sum(causes.values())}, "
                       f"more than the {counted(numbers['failure'], 'failure')}")
    for human, split in (numbers.get("goals_differ") or {}).items():
        won = split.get("robot_goal", 0) + split.get("human_goal", 0)
        if won > split["trials"] or (trials is not None and split["trials"] > trials):
            _fail(f"{key}.goals_differ.{human}: the goals won ({won}) and its trials ({split['trials']}) must not "
                  f"exceed its trials and the role's ({trials})", numbers["goals_differ"].at(human),
                  f"{key}.goals_differ.{human}")


def _check_population(name: str, subjects: int, path: Path, where) -> None:
    """The population file loads and has a subject for every one the roles need (before any trial runs)."""
    population = load_population(name, path.parent, where, key="population")
    if population.size < subjects:
        _fail(f"the roles need {counted(subjects, 'subject')}, population {name!r} has {population.size}", where,
              "population")


def _chart_names(spec) -> set[str]:
    names = {spec.name} | {lib.name for lib in spec.uses}
    for include in spec.includes():
        names |= _chart_names(include.spec)
    return names


def success_goals(rules) -> dict[str, frozenset]:
    """{human commitment: where the tray may end for one of the chart's success rules to hold}
    (`robot`, `human`, `any`, `none`): what bounds a pairing's success (runtime/study/report.py)."""
    out = {}
    for human in COMMITMENTS:
        goals = set()
        for rule in rules or ():
            if rule.cls == "success" and (not rule.humans or human in rule.humans):
                goals |= {"any"} if rule.any_goal else set(rule.goals)
        out[human] = frozenset(goals)
    return out


def check_behaviours(config: StudyConfig) -> None:
    """Load and compile every behaviour the study uses, with its overrides at every sweep point,
    before any trial runs: an unknown parameter or a bad value is an error now, at its line."""
    from ..control.vocabulary import ROBOT_VOCABULARY

    used = {r["robot"] for r in config.roles if r["trials"] > 0}
    paths = {role: resolve_behaviour(str(config.behaviours[role]), config.path.parent, config.search) for role in used}
    specs = {role: statecharts.load(path, require_bound=False, search=config.search) for role, path in paths.items()}
    config.charts = {role: _chart_names(spec) for role, spec in specs.items()}
    config.takes_goal = {role: "robot_goal" in spec.params for role, spec in specs.items()}
    config.success_goals = {role: success_goals(spec.outcomes) for role, spec in specs.items()}
    for role, path in paths.items():
        seen = set()  # the points whose overrides reach this role's charts alike are one check
        for point in config.grid():
            overrides = config.overrides_for(role, point)
            key = repr(sorted(overrides.items(), key=lambda item: str(item[0])))
            if key in seen:
                continue
            seen.add(key)
            if config.takes_goal[role]:  # bound, as every trial of the role binds it (one load checks both)
                overrides["robot_goal"] = 0
            spec = statecharts.load(path, overrides=overrides, require_bound=config.takes_goal[role],
                                    search=config.search)
            chart = statecharts.compile(spec, ROBOT_VOCABULARY)
            n_goals = len(config.goal_names())
            if chart.max_goal is not None and chart.max_goal >= n_goals:  # as a trial's build refuses it
                _fail(f"goal g{chart.max_goal + 1} is not a goal of this study's layout (it has g1 to g{n_goals})",
                      chart.goal_literals[chart.max_goal], "trial.goals")
