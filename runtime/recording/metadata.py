"""What a trial's recording says besides its periods: the happenings and the metadata records.

Read from a `TrialResult` (runtime/trial.py) by its attributes; nothing here imports the trial.
The config record holds what a replay needs to run the trial again: the config file's text, the
chart's name and every chart file reached (path, sha256 and text), every parameter as resolved,
the intent model's file and sha256.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from ..charts import chart_files
from ..version import version


def _json(value) -> str:
    return json.dumps(value, sort_keys=True, default=str, allow_nan=False)


def _partner(config):
    """The trial's partner as it ran, its population named as the config named it (the loaded one is an object)."""
    partner = config.partner
    if not isinstance(partner, dict) or isinstance(partner.get("population"), (str, type(None))):
        return partner
    given = (config.raw.get("partner") or {}).get("population") if isinstance(config.raw, dict) else None
    return {**partner, "population": given if isinstance(given, str) else partner["population"].name}


def _text(path) -> str | None:
    try:
        return Path(path).read_bytes().decode("utf-8")  # bytes as they are: no newline translated
    except (OSError, UnicodeDecodeError):
        return None


def _file(path) -> dict:
    """A file as a replay checks it: its path, the sha256 of its bytes and its text."""
    text = _text(path)
    return {"file": str(path), "sha256": None if text is None else hashlib.sha256(text.encode()).hexdigest(),
            "text": text}


def plant_sensor_rate(plant: dict | None) -> float | None:
    """The rate a trial's force filter is designed for, from its `plant:` config: a simulated tray's
    sensor rate, or a UR's slowest force source (the plant's own rule, read off its hardware config;
    nothing connects); None when it cannot be told (a hardware file changed or gone)."""
    if not plant:
        return None
    plant = dict(plant)
    try:
        if plant.get("kind", "sim") == "ur":
            from types import SimpleNamespace  # the UR's modules only for a UR plant

            from proactive_hri.plant.ur.factory import load_for_trial
            from proactive_hri.plant.ur.plant import UrPlant

            return float(UrPlant.sensor_rate.fget(SimpleNamespace(config=load_for_trial(plant))))
        if plant.get("kind", "sim") == "sim":
            from proactive_hri.plant.tray import TrayParams  # pymunk's tray only for a simulated plant

            return float(TrayParams(**dict(plant.get("tray") or {})).sensor_rate)
    except Exception:  # noqa: BLE001 - a record is no place to fail: the replay then reads the readings' stamps
        return None
    return None


def _sensor_rate(result) -> float | None:
    rate = getattr(result, "sensor_rate", None)  # the result's own, should it carry one
    if rate is None and result.config is not None:
        rate = plant_sensor_rate(result.config.plant)
    return None if rate is None else float(rate)


def trial_record(result) -> tuple[list[tuple[float, str, dict]], dict[str, dict[str, str]]]:
    """(happenings, metadata) of a trial's recording."""
    happenings = [(t, "/hlc/transition", {"source": a, "target": b}) for t, a, b in result.trace]
    happenings += [(t, "/protocol/event", {"source": "robot", "name": name, "detail": str(detail)})
                   for t, name, detail in result.robot_events]
    happenings += [(t, "/protocol/event", {"source": "partner", "name": name, "detail": str(detail)})
                   for t, name, detail in result.partner_events]
    config = result.config
    charts = {}
    if result.chart is not None:
        for file in dict.fromkeys(chart_files(result.chart.spec)):
            entry = _file(file)
            charts[entry.pop("file")] = entry
    model = None  # the recogniser's model: replay must decide as the trial did
    if result.parameters.get("intent_lda", True) is not False:
        from ..intent.factory import DEFAULT_MODEL  # the intent package only for a chart that uses the LDA

        model = _file(DEFAULT_MODEL)
        del model["text"]  # the model is data, not a config: its digest names it
    meta_config = {
        "trial": result.name,
        "behaviour": result.behaviour,
        "charts": _json(charts),
        "parameters": _json(result.parameters),
        "seed": str(result.seed),
        "robot_goal": result.robot_goal or "",
        "intent_model": _json(model),
        "proactive_version": version(),
    }
    rate = _sensor_rate(result)
    if rate is not None:
        meta_config["sensor_rate_hz"] = repr(rate)  # the filter's design: a replay designs the same one
    if config is not None:
        meta_config.update({
            "config_file": str(config.path),
            "config_text": _text(config.path) or "",
            "chart_file": str(config.behaviour_path),
            "overrides": _json(dict(config.overrides)),
            "partner": _json(_partner(config)),
            "plant": _json(config.plant),
            "goals": _json(config.goals),
            "duration_limit_s": repr(float(config.duration)),
        })
    summary = result.summary()
    outcome = {"summary": _json(summary), "class": str(summary.get("class")), "reason": str(summary.get("reason")),
               "outcome": summary["outcome"], "goal_reached": summary["goal_reached"] or "",
               "duration_s": repr(summary["duration_s"])}
    return happenings, {"config": meta_config, "outcome": outcome}
