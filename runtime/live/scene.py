"""What a live page draws that does not change during a trial: the chart (as `proactive diagram`
draws it, SVG), its states and guarded arrows, the goals and the tray, the force lines, the config.

From a trial's config before it runs (`scene_of_trial`), or from a recording's metadata
(`scene_of_recording`: the chart files the recording holds, compiled again).
"""

from __future__ import annotations

import hashlib
import json
import tempfile
from pathlib import Path

import yaml

from proactive_hri import statecharts
from proactive_hri.plant.goals import GoalLayout
from proactive_hri.statecharts.diagram import DiagramError

from ..control.vocabulary import ROBOT_VOCABULARY
from .frames import FRAME_FIELDS, FRAME_RATE

LINES = ("F_abort", "F_C")  # thresholds drawn across the force traces, when the chart has them
SAFETY_NOTE = ("The Stop button is a convenience, not a safety function: the teach pendant's emergency stop "
               "and the UR watchdog are.")


def _edge_label(transition) -> str:
    parts = []
    if transition.after is not None:
        parts.append(f"after {transition.after.text} s")
    if transition.when is not None:
        parts.append(f"when {transition.when.text}")
    return " ".join(", ".join(parts).split())


def chart_part(chart) -> dict:
    """The chart's SVG (None, with the reason, without Graphviz), each state's id in it, each arrow's guard."""
    try:
        svg, why = statecharts.render(chart, "svg").decode(), None
    except DiagramError as exc:
        svg, why = None, str(exc)
    nodes = chart.nodes
    return {
        "chart": chart.name,
        "svg": svg,
        "svg_missing": why,
        "states": {n.path: n.engine_id for n in nodes},
        "compound": [n.path for n in nodes if n.children],
        "edges": [{"source": nodes[e.source].path, "target": nodes[e.target].path, "label": _edge_label(e.transition)}
                  for e in chart.edges],
    }


def _layout(goals: dict) -> GoalLayout:
    goals = dict(goals or {})
    if "angles_deg" in goals:
        goals["angles_deg"] = tuple(goals["angles_deg"])
    return GoalLayout(**goals)


def _partner_text(partner) -> str:
    if not partner:
        return "none"
    keys = ("kind", "commitment", "goal", "population", "subject")
    named = {k: getattr(partner[k], "name", partner[k]) for k in keys if partner.get(k) is not None}  # a loaded population by name
    return ", ".join(f"{k} {v}" for k, v in named.items())


def _base(mode: str, name: str, behaviour: str, parameters: dict, goals: dict, plant: dict, partner, seed,
          robot_goal, chart, robot: bool) -> dict:
    layout = _layout(goals)
    tray = (plant or {}).get("tray") or {}
    scene = {
        "mode": mode,  # live | recording
        "robot": robot,  # a UR trial: the page has a Stop button
        "safety_note": SAFETY_NOTE if robot else None,
        "fields": list(FRAME_FIELDS),
        "frame_rate": FRAME_RATE,
        "config": {"trial": name, "behaviour": behaviour, "robot_goal": robot_goal or "none",
                   "plant": (plant or {}).get("kind", "sim"), "partner": _partner_text(partner), "seed": seed},
        "goals": [{"name": f"g{i + 1}", "x": x, "y": y} for i, (x, y) in enumerate(layout.positions)],
        "site_radius": layout.site_radius,
        "tray": {"length": float(tray.get("length", 0.61)), "width": float(tray.get("width", 0.31))},
        "lines": {k: float(parameters[k]) for k in LINES if isinstance(parameters.get(k), (int, float))},
        "control_rate": float(parameters.get("control_rate", 500.0)),
        "hlc_rate": float(parameters.get("hlc_rate", 50.0)),
    }
    scene.update(chart_part(chart) if chart is not None else
                 {"chart": behaviour, "svg": None, "svg_missing": "the chart could not be compiled again",
                  "states": {}, "compound": [], "edges": []})
    return scene


def scene_of_trial(config, robot: bool = False) -> dict:
    """The scene of a trial about to run (a TrialConfig)."""
    from ..trial import trial_behaviour  # the trial machinery only for a trial about to run

    spec, chart, _, _ = trial_behaviour(config)
    return _base("live", config.name, spec.name, dict(spec.parameters), config.goals, config.plant, config.partner,
                 config.seed, None if config.robot_goal is None else str(config.robot_goal), chart, robot)


def _chart_from_record(meta: dict):
    """The recorded chart compiled again: from its files where they still hold the recorded bytes,
    else from the texts the recording keeps, laid out in a temporary folder as they were."""
    charts = json.loads(meta.get("charts") or "{}")
    main = meta.get("chart_file")
    if not charts or not main or main not in charts:
        return None
    same = all(Path(f).is_file() and hashlib.sha256(Path(f).read_bytes()).hexdigest() == e.get("sha256")
               for f, e in charts.items())
    overrides = json.loads(meta.get("overrides") or "{}")
    if meta.get("robot_goal"):
        overrides = {**overrides, "robot_goal": int(meta["robot_goal"].lstrip("g")) - 1}

    def compiled(root: Path | None):
        place = (lambda f: Path(f)) if root is None else (lambda f: root / Path(f).relative_to(Path(f).anchor))
        search = tuple(dict.fromkeys(place(f).parent for f in charts))
        for tried in (overrides, {}):  # the overrides as recorded; without them the arrows are the same
            try:
                return statecharts.compile(statecharts.load(place(main), overrides=tried, search=search),
                                           ROBOT_VOCABULARY)
            except Exception:  # noqa: BLE001 - a chart this version cannot compile: the page shows no chart
                continue
        return None

    if same:
        return compiled(None)
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        for f, entry in charts.items():
            if entry.get("text") is None:
                return None
            path = root / Path(f).relative_to(Path(f).anchor)
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(entry["text"], encoding="utf-8")
        return compiled(root)


def _recorded_partner(meta: dict):
    """The partner as the trial's config file wrote it (its population by name), else as recorded."""
    try:
        written = yaml.safe_load(meta.get("config_text") or "")
    except yaml.YAMLError:
        written = None
    recorded = json.loads(meta.get("partner") or "null")
    if isinstance(written, dict) and isinstance(written.get("partner"), dict) and isinstance(recorded, dict):
        population = written["partner"].get("population")
        if isinstance(population, str):
            recorded = {**recorded, "population": population}
    return recorded


def scene_of_recording(recording) -> dict:
    """The scene of a recorded trial (a Recording), from its `config` and `outcome` metadata."""
    meta = recording.metadata.get("config", {})
    parameters = json.loads(meta.get("parameters") or "{}")
    plant = json.loads(meta.get("plant") or "{}") or {"kind": "sim"}
    chart = _chart_from_record(meta)
    scene = _base("recording", meta.get("trial", recording.path.stem), meta.get("behaviour", "?"), parameters,
                  json.loads(meta.get("goals") or "{}"), plant, _recorded_partner(meta),
                  meta.get("seed"), meta.get("robot_goal") or None, chart, False)
    scene["file"] = str(recording.path)
    return scene
