"""`--dry-run`: connect, check, read and command zero twist; nothing moves.

Everything a trial does before its first non-zero command — preflight (reachable, controller
version, model, safety state), limits, watchdog, sensor bias, task frame — then `seconds` of the
500 Hz loop commanding zero twist, so link, time stamps and sensor freshness are all exercised.
"""

from __future__ import annotations

import statistics

from ..protocol import Pose, Twist
from .beeps import Beeper


def dry_run(config, seconds: float = 2.0, goals=None) -> dict:
    from .plant import UrPlant  # the adapter only for a UR plant

    with UrPlant(config, goals, beeper=Beeper(enabled=False)) as plant:
        first = plant.reset(Pose())
        last = first
        for _ in range(int(round(seconds / config.period))):
            last = plant.read()
            plant.command(Twist())
            plant.step(config.period)
        stats = plant.stats
        return {
            "host": config.robot.host,
            "controller": ".".join(map(str, plant.robot_info["version"])),
            "model": plant.robot_info["model"],
            "cycles": stats.cycles,
            "period_median_ms": round(1e3 * statistics.median(stats.periods), 3) if stats.periods else None,
            "missed_cycles": stats.missed,
            "pose": tuple(round(v, 4) for v in last.pose),
            "robot_wrench": tuple(round(v, 3) for v in last.robot_wrench),
            "human_wrench": tuple(round(v, 3) for v in last.human_wrench),
            "sensor_rate": plant.sensor_rate,
            "sensor_rejected": plant.report().get("sensor_rejected", {}),  # datagrams refused, by reason
        }
