"""Run the human-human baseline: every pairing's trials, one row each, seeded and deterministic.

Per trial, from the config's seed and the pairing's and trial's index: two different subjects of
the population, the goals (different or the same, uniform), and the trial's own seed. A row says
what a human-human study measures:

- `duration_s`: start (both hands grasped, the second beep) to the tray on a goal site; None on a
  stalemate (no goal site within the time limit);
- `decision_s`: start to the moment from which both partners head to the goal the tray reached
  (one leading or helping toward it, the other doing the same or following), for good;
- `conflicts_s`: the episodes in which both head to different goals, each one's length;
- `prevailed`: whose goal the tray reached: `a`, `b`, `both` (the same goal), `other`, `stalemate`.
"""

from __future__ import annotations

import numpy as np

from proactive_hri.plant.dyad import DyadRun, DyadWorld, run_dyad
from proactive_hri.plant.humans import HumanPartner

from .config import DT, BaselineConfig, Pairing


def draw_trial(config: BaselineConfig, pairing_index: int, trial: int):
    """(subject a, subject b, goal a, goal b, trial seed) of one trial, from the config's seed alone."""
    pairing = config.pairings[pairing_index]
    rng = np.random.default_rng([config.seed, pairing_index, trial])
    a, b = (int(s) for s in rng.choice(config.population.size, 2, replace=False))
    n = len(config.layout.positions)
    goal_a = int(rng.integers(n))
    if pairing.goals == "same":
        goal_b = goal_a
    else:
        goal_b = int((goal_a + rng.integers(1, n)) % n)
    seed = int(rng.integers(2**32))
    return a, b, (None if pairing.a == "none" else goal_a), (None if pairing.b == "none" else goal_b), seed


def _agrees(heading, goal) -> bool:
    return heading == goal or heading == "follow"


def measure(run: DyadRun) -> dict:
    """Decision time and conflict episodes from the partners' headings over the trial."""
    start = run.start_t
    goal = run.goal_reached
    decided = None
    conflicts, conflict_since = [], None
    for t, ha, hb in run.headings:
        together = goal is not None and _agrees(ha, goal) and _agrees(hb, goal) and goal in (ha, hb)
        if together and decided is None:
            decided = t
        elif not together:
            decided = None
        fighting = isinstance(ha, int) and isinstance(hb, int) and ha != hb
        if fighting and conflict_since is None:
            conflict_since = t
        elif not fighting and conflict_since is not None:
            conflicts.append(t - conflict_since)
            conflict_since = None
    if conflict_since is not None:
        conflicts.append(run.end_t - conflict_since)
    return {
        "duration_s": None if goal is None or start is None else round(run.end_t - start, 3),
        "decision_s": None if decided is None or start is None else round(max(0.0, decided - start), 3),
        "conflicts_s": [round(c, 3) for c in conflicts],
    }


def run_trial(config: BaselineConfig, pairing_index: int, trial: int) -> dict:
    pairing: Pairing = config.pairings[pairing_index]
    sa, sb, ga, gb, seed = draw_trial(config, pairing_index, trial)
    a = HumanPartner(config.population.params(sa), pairing.a, ga, config.tray.handle_offset)
    b = HumanPartner(config.population.params(sb), pairing.b, gb, -config.tray.grip_offset)
    world = DyadWorld(config.tray, config.layout, a, b, config.body_damping)
    run = run_dyad(world, np.random.default_rng(seed), config.duration, DT)
    reached = run.goal_reached
    if reached is None:
        prevailed = "stalemate"
    elif reached == ga and reached == gb:
        prevailed = "both"
    elif reached == ga:
        prevailed = "a"
    elif reached == gb:
        prevailed = "b"
    else:
        prevailed = "other"
    name = lambda g: None if g is None else f"g{g + 1}"  # noqa: E731
    mistakes = [n for events in run.events for _, n, _ in events if n in ("goal_swap", "indecisive")]
    return {
        "pairing": pairing.label, "a": pairing.a, "b": pairing.b, "goals": pairing.goals, "trial": trial,
        "subject_a": sa, "subject_b": sb, "goal_a": name(ga), "goal_b": name(gb), "seed": seed,
        "tray_goal": name(reached), "prevailed": prevailed, "peak_stretch_N": round(run.peak_stretch, 3),
        "gave_up": [who for who, events in zip("ab", run.events) if any(n == "give_up" or n == "decide_give_up" for _, n, _ in events)],
        "mistakes": mistakes, **measure(run),
    }


def run_baseline(config: BaselineConfig) -> list[dict]:
    return [run_trial(config, i, k) for i in range(len(config.pairings)) for k in range(config.trials)]
