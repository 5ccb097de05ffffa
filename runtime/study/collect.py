"""`proactive intent collect`: run every trial of a protocol and save the annotated dataset."""

from __future__ import annotations

import math
import shutil
from pathlib import Path
from typing import Callable

import numpy as np
import yaml

from proactive_hri.plant.goals import GoalLayout

from ..config import load_trial_config
from ..control.recorder import COLUMNS as REC
from ..intent.annotation import action_phase, intent_onset
from ..intent.dataset import COLUMN_NAMES, Dataset
from ..intent.protocol import PlannedTrial, Protocol, load_protocol, plan
from ..partner_files import checked_population, plain_sources
from ..trial import run_trial

_FROM_RECORDER = ("t", "FH_x", "FH_y", "FH_tz", "x", "y", "yaw", "vx", "vy", "wz",
                  "Fstr_x", "Fstr_y", "Fstr_tz", "Fact_x", "Fact_y")


def _goal_name(g):
    return None if g is None else f"g{g + 1}"


def run_planned(trial: PlannedTrial, protocol: Protocol, trials_dir: Path, population=None):
    """Write the trial's config file, run it, return (TrialResult, config path)."""
    path = trials_dir / f"{trial.name}.yaml"
    path.write_text(yaml.safe_dump(trial.trial_config(protocol), sort_keys=False), encoding="utf-8")
    config = load_trial_config(path)
    if population is not None and isinstance((config.partner or {}).get("population"), str):
        config.partner["population"] = population  # the loaded file: plant/ reads no files
    return run_trial(config), path


def samples_of(result, index: int, label: int, protocol: Protocol) -> tuple[np.ndarray, dict]:
    """The trial's 250 Hz recogniser inputs, annotated, and its entry for the trial table."""
    data = result.recorder.data
    p = result.parameters
    every = int(round(float(p["control_rate"]) / float(p["intent_rate"])))
    rows = data[::every]  # recorder row k is loop step k; intent runs on steps k % every == 0
    rate = float(p["intent_rate"])
    block = np.zeros((len(rows), len(COLUMN_NAMES)))
    for name in _FROM_RECORDER:
        block[:, COLUMN_NAMES.index(name)] = rows[:, REC.index(name)]
    block[:, COLUMN_NAMES.index("trial")] = index
    block[:, COLUMN_NAMES.index("label")] = label
    fh = np.hypot(rows[:, REC.index("FH_x")], rows[:, REC.index("FH_y")])
    ann = protocol.annotation
    onset = intent_onset(result.partner_events, ann["start_event"])
    phase = action_phase(rows[:, 0], fh, rate, ann["action_force"], ann["action_min_time"], onset)
    if phase is not None:
        block[phase[0]:phase[1], COLUMN_NAMES.index("action")] = 1.0
    entry = {
        "outcome": str(result.outcome),
        "goal_reached": result.goal_reached,
        "duration_s": round(result.duration_s, 4),
        "intent_onset_s": round(onset, 4) if np.isfinite(onset) else None,
        "action": None if phase is None else {"first": phase[0], "stop": phase[1],
                                              "onset_s": round(float(rows[phase[0], 0]), 4)},
        "max_abs_Fact_N": round(float(np.max(np.hypot(rows[:, REC.index("Fact_x")], rows[:, REC.index("Fact_y")]))), 4)
        if len(rows) else 0.0,
        "partner_events": [[round(t, 4), name, detail] for t, name, detail in result.partner_events],
    }
    return block, entry


def collect(protocol_path: str | Path, out: str | Path, progress: Callable[[str], None] | None = None) -> Dataset:
    protocol = load_protocol(protocol_path)
    out = Path(out)
    trials_dir = out / "trials"
    if trials_dir.exists():
        shutil.rmtree(trials_dir)
    trials_dir.mkdir(parents=True)
    population = (plain_sources(checked_population(protocol.population_path))  # each source as text, as plant/ takes it
                  if protocol.population_path is not None else None)
    blocks, table, rate, idle_force = [], [], 250.0, None
    for index, trial in enumerate(plan(protocol)):
        result, path = run_planned(trial, protocol, trials_dir, population)
        block, entry = samples_of(result, index, trial.goal, protocol)
        rate = float(result.parameters["intent_rate"])
        idle_force = float(result.parameters["idle_force"])
        blocks.append(block)
        table.append({
            "name": trial.name, "split": trial.split, "subject": trial.subject, "goal": _goal_name(trial.goal),
            "robot_goal": _goal_name(trial.robot_goal), "seed": trial.seed, "config": f"trials/{path.name}",
            "rows": [sum(len(b) for b in blocks[:-1]), sum(len(b) for b in blocks)], **entry,
        })
        if progress is not None:
            onset = entry["action"]["onset_s"] if entry["action"] else math.nan
            progress(f"{trial.name:24s} {trial.split:6s} human {_goal_name(trial.goal)}"
                     + (f" robot {_goal_name(trial.robot_goal)}" if trial.robot_goal is not None else "")
                     + f": {result.outcome}, tray on {entry['goal_reached'] or 'no goal'}, action from {onset:.2f} s")
    shutil.copyfile(protocol.path, out / "protocol.yaml")
    dataset = Dataset(np.concatenate(blocks) if blocks else np.zeros((0, len(COLUMN_NAMES))), table,
                      [list(g) for g in _positions(protocol)], protocol.plain(), rate,
                      {"protocol_file": protocol.path.name, "idle_force": idle_force})
    dataset.save(out)
    return dataset


def _positions(protocol: Protocol):

    goals = {k: (tuple(v) if k == "angles_deg" else v) for k, v in protocol.goals.items()}
    return GoalLayout(**goals).positions
