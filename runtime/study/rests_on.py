"""What a study's (or a baseline's) results rest on: every rule and value it ran whose `source:` is an
assumption, with its value as run.

Three places hold them: the charts each robot role ran (parameters with the study's overrides applied,
transitions and states, the included charts' too), the population its simulated humans were drawn from,
and the config's own numbers (`roles:` entries and `sources:`, whose keys name the config's own values).
A report lists them so that a reader can tell a reproduced figure from an assumed one.
"""

from __future__ import annotations

from pathlib import Path

from proactive_hri import statecharts
from proactive_hri.config import provenance

from ..config import ConfigError, resolve_behaviour
from ..partner_files import population_path, population_rows


def _chart_rows(spec) -> list[provenance.Row]:
    """The sources table of a chart as it ran: every parameter it sees (its libraries' too) at its value
    after overrides, and the transitions and states of it and of every chart it includes."""
    rows = [provenance.Row(name, provenance.value_text(p.value), p.source, p.where) for name, p in spec.params.items()]
    seen, stack = set(), [spec]
    while stack:
        chart = stack.pop()
        if chart.name in seen:
            continue
        seen.add(chart.name)
        own = provenance.chart_rows(chart)
        rows += [r for r in own if " -> " in r.item or r.item.endswith("(state)")]
        if chart is not spec:  # an included chart's parameters, as its `with:` bound them
            rows += [provenance.Row(f"{chart.name}.{r.item}", r.value, r.source, r.where) for r in own
                     if " -> " not in r.item and not r.item.endswith("(state)")]
        stack += [include.spec for include in chart.includes()]
    return rows


def _entry(where: str, row: provenance.Row) -> dict:
    return {"in": where, "item": row.item, "value": row.value, "source": row.source.text if row.source else None,
            "file": Path(row.where.file).name, "line": row.where.line}


def _assumed(where: str, rows: list[provenance.Row]) -> list[dict]:
    return [_entry(where, r) for r in rows if r.source is not None and r.source.cls == "assumption"]


def config_sources(raw) -> list[tuple[str, str, provenance.Source]]:
    """(key, value, source) for each of a config's own sourced numbers: its `roles:` entries and `sources:`."""
    out = []
    for i, role in enumerate(raw.get("roles") or []):
        if "source" in role:
            source = provenance.read(role["source"], role.value_at("source"))[0]
            value = f"{role['robot']} vs {role['human']}: {role['trials']} trials"
            if "different_goals" in role:
                value += f", goals differ {role['different_goals']}"
            out.append((f"roles[{i}]", value, source))
    declared = raw.get("sources") or {}
    for key in declared:
        source = provenance.read(declared[key], declared.value_at(key))[0]
        out.append((str(key), provenance.value_text(value_at(raw, str(key))), source))
    return out


def config_rows(raw) -> list[provenance.Row]:
    """The sources table of a study or baseline config: its sourced `roles:` entries and `sources:` keys."""
    return [provenance.Row(key, value, source, source.where) for key, value, source in config_sources(raw)
            if source is not None]


def value_at(raw, dotted: str):
    """The config's value at a dotted key (`trial.limits.duration`), None where it has none."""
    node = raw
    for part in dotted.split("."):
        if isinstance(node, list) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        elif isinstance(node, dict) and part in node:
            node = node[part]
        else:
            return None
    return node


def check_sources_named(raw) -> None:
    """Each key of a config's `sources:` names a value of the file (a source of nothing is a typo)."""
    declared = raw.get("sources") or {}
    for key in declared:
        if value_at(raw, str(key)) is None:
            raise ConfigError(f"sources.{key}: this file has no value at {key!r} for it to be the source of",
                              declared.at(key), key=f"sources.{key}", hint="name a key of this file, dotted: trial.limits.duration")


def _own(name: str, raw, path: Path) -> list[dict]:
    return [{"in": name, "item": key, "value": value, "source": source.text, "file": path.name,
             "line": source.where.line}
            for key, value, source in config_sources(raw) if source is not None and source.cls == "assumption"]


def study_assumptions(config) -> list[dict]:
    """The assumptions the study `config` ran: its own, its population's, then each robot role's charts'."""
    out = _own(f"study {config.name}", config.raw, Path(config.path))
    people = population_rows(population_path(config.population, config.path.parent))
    if not getattr(config, "restart", False):  # the restart_* entries act only where the study turns `restart:` on
        people = [r for r in people if not r.item.startswith("restart_")]
    out += _assumed(f"population ({config.population})", people)
    for role in config.behaviours:
        if not any(r["robot"] == role and r["trials"] for r in config.roles):
            continue
        path = resolve_behaviour(str(config.behaviours[role]), config.path.parent, config.search)
        spec = statecharts.load(path, overrides=config.overrides_for(role), require_bound=False, search=config.search)
        out += _assumed(f"{role} ({spec.name})", _chart_rows(spec))
    return out


def baseline_assumptions(config) -> list[dict]:
    """The assumptions a human-human baseline ran: its config's own, then its population's."""
    from proactive_hri.config.source import load_yaml

    path = Path(config.path)
    raw = load_yaml(path)  # checked when the baseline loaded it
    out = _own(f"baseline {config.name}", raw, path)
    name = str(raw["population"])
    return out + _assumed(f"population ({name})", population_rows(population_path(name, path.parent)))


def merged(assumptions: list[dict]) -> list[dict]:
    """One entry per item, value and place in a file, naming every role (or file) that ran it."""
    out: dict[tuple, dict] = {}
    for a in assumptions:
        key = (a["item"], a["value"], a["file"], a["line"])
        if key in out:
            out[key]["in"] += f", {a['in']}"
        else:
            out[key] = dict(a)
    return list(out.values())


def markdown(assumptions: list[dict]) -> list[str]:
    """The report's section: one table row per assumption, grouped by where it is."""
    lines = ["## What this rests on", "",
             "Every rule and value these results ran whose `source:` is an assumption (neither a sentence of the paper "
             "nor a citation), with its value as run (the study's overrides applied): the config's own, the "
             "population's, and each robot role's charts'. `proactive check --sources FILE` lists every source.", ""]
    if not assumptions:
        return lines + ["None.", ""]
    for a in merged(assumptions):
        why = " ".join(str(a["source"]).split())
        value = f" = {a['value']}" if a["value"] else " (a rule)"
        lines.append(f"- {a['in']}: `{a['item']}`{value} ({a['file']}:{a['line']}): {why}")
    return lines + [""]
