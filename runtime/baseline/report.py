"""The baseline's figures beside the human-human facts: a table, a markdown file and one plot."""

from __future__ import annotations

import statistics
from pathlib import Path

from proactive_hri.config.wording import counted

from ..study import rests_on
from .config import BaselineConfig


def _median(values):
    return statistics.median(values) if values else None


def _range(values) -> str:
    return f"{min(values):.1f}-{max(values):.1f}" if values else "–"


def _fmt(value, digits: int = 1) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def _within(values, low: float, high: float) -> str:
    if not values:
        return "–"
    inside = sum(1 for v in values if low <= v <= high)
    return f"{inside}/{len(values)}"


def summary(config: BaselineConfig, rows: list[dict]) -> dict:
    """Per pairing and over all trials: durations, decision times, conflict episodes, who prevailed."""
    groups = {p.label: [r for r in rows if r["pairing"] == p.label] for p in config.pairings}
    groups["all"] = rows
    out = {}
    for label, rs in groups.items():
        durations = [r["duration_s"] for r in rs if r["duration_s"] is not None]
        decisions = [r["decision_s"] for r in rs if r["decision_s"] is not None]
        conflicts = [c for r in rs for c in r["conflicts_s"]]
        prevailed = {k: sum(1 for r in rs if r["prevailed"] == k) for k in ("a", "b", "both", "other", "stalemate")}
        out[label] = {
            "trials": len(rs), "durations": durations, "decisions": decisions, "conflicts": conflicts,
            "duration_median": _median(durations), "decision_median": _median(decisions),
            "conflict_median": _median(conflicts), "prevailed": prevailed,
            "peak_stretch_median": _median([r["peak_stretch_N"] for r in rs]),
        }
    return out


def table(config: BaselineConfig, rows: list[dict]) -> str:
    s = summary(config, rows)
    f = config.facts
    d, dec, c = f["duration_s"], f["decision_s"], f["conflict_s"]
    lines = [
        f"| pairing (a vs b) | trials | duration median s, range | in the human-human study's {d['low']:g}-{d['high']:g} s | decision median s, range "
        f"| in the human-human study's {dec['low']:g}-{dec['high']:g} s | conflict episodes, median s | a's goal / b's goal / same / other / stalemate "
        f"| peak stretch median N |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for label, g in s.items():
        p = g["prevailed"]
        lines.append(
            f"| {label} | {g['trials']} | {_fmt(g['duration_median'])}, {_range(g['durations'])} | "
            f"{_within(g['durations'], d['low'], d['high'])} | {_fmt(g['decision_median'])}, {_range(g['decisions'])} | "
            f"{_within(g['decisions'], dec['low'], dec['high'])} | {len(g['conflicts'])}, {_fmt(g['conflict_median'])} | "
            f"{p['a']} / {p['b']} / {p['both']} / {p['other']} / {p['stalemate']} | {_fmt(g['peak_stretch_median'])} |"
        )
    lines.append(
        f"| **human-human** | | {d['median']:g}, {d['low']:g}-{d['high']:g} (1) | | {dec['low']:g}-{dec['high']:g} "
        f"(2) | | {c['median']:g} (3) | not published in these sources | |"
    )
    lines += ["", *(f"({k}) {fact['source']}" + ("  " if k < 3 else "") for k, fact in enumerate((d, dec, c), start=1))]
    return "\n".join(lines)


def markdown(config: BaselineConfig, rows: list[dict], plot_name: str | None) -> str:
    parts = [
        f"# Baseline {config.name}",
        "",
        config.doc,
        "",
        f"Config `{config.path}`, seed {config.seed}, {counted(config.trials, 'trial')} per pairing, population "
        f"`{config.population.name}` ({counted(config.population.size, 'subject')}; two different subjects per trial). "
        "Partner a holds the -x handle, b the +x end. Durations and decisions count from the start (both hands grasped) "
        "to the tray on a goal site; a decision is the moment from which both partners head to the goal the tray reached "
        "(leading, helping or following); a conflict episode is a stretch of time in which both head to different goals.",
        "",
        table(config, rows),
        "",
    ]
    parts += rests_on.markdown(rests_on.baseline_assumptions(config))
    if plot_name:
        parts += [f"![baseline]({plot_name})", ""]
    return "\n".join(parts)


def report_json(config: BaselineConfig, rows: list[dict]) -> dict:
    """The report's figures as data: the summary per pairing and what the baseline rests on."""
    return {"baseline": config.name, "trials": len(rows), "summary": summary(config, rows),
            "rests_on": rests_on.merged(rests_on.baseline_assumptions(config))}


def plot(config: BaselineConfig, rows: list[dict], path: Path) -> Path:
    from matplotlib.figure import Figure  # matplotlib only when the figure is drawn

    s = summary(config, rows)
    labels = [p.label for p in config.pairings]
    fig = Figure(figsize=(10, 4.2))
    axes = fig.subplots(1, 2, sharey=True)
    d, dec = config.facts["duration_s"], config.facts["decision_s"]
    for ax, key, fact, title in ((axes[0], "durations", d, "trial duration"), (axes[1], "decisions", dec, "decision after start")):
        ax.axvspan(fact["low"], fact["high"], color="tab:green", alpha=0.15, label="human-human range (Rysbek et al. 2023)")
        if "median" in fact:
            ax.axvline(fact["median"], color="tab:green", ls="--", lw=1, label="human-human median (Rysbek et al. 2023)")
        for i, label in enumerate(labels):
            values = s[label][key]
            ax.plot(values, [i] * len(values), "o", ms=4, alpha=0.6, color="tab:blue")
        ax.set_title(f"{title}, s (dots: simulated dyads)", fontsize=9)
        ax.set_xlabel("s")
        ax.legend(fontsize=7, loc="lower right")
    axes[0].set_yticks(range(len(labels)))
    axes[0].set_yticklabels(labels, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path
