"""The study's figures: outcomes per role (beside the study's reference, where it declares one),
time in tagged states, and the paper's example-trial figure (projected power, F_act, F_str,
active state over time). Each is saved as PNG to `out`, a path or a binary file."""

from __future__ import annotations

from pathlib import Path
from typing import BinaryIO

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure  # not pyplot: files only, no GUI state, a lighter import
from matplotlib.ticker import MaxNLocator

from .report import point_label

DPI = 110


def save_png(fig: Figure, out: Path | BinaryIO) -> Path | BinaryIO:
    """The figure as PNG, through the Agg canvas itself: `savefig` would first draw it once more,
    unseen, for the placeholder layout engine `tight_layout` leaves behind."""
    fig.set_dpi(DPI)
    FigureCanvasAgg(fig).print_png(out)
    return out


KINDS = {"success": "tab:green", "failure": "tab:red", "abort": "tab:orange", "stalemate": "tab:purple",
         "not_judged": "tab:gray", "errors": "black"}


def outcomes_plot(summary: dict, out: Path | BinaryIO, reference: dict | None = None,
                  point: str = "") -> Path | BinaryIO:
    """One bar per role, split by class; a pale bar beside it for the role's reference numbers; `point`:
    the sweep point the summary is of, for the title ("" without a sweep)."""
    return save_png(outcomes_figure(summary, reference, point), out)


def outcomes_figure(summary: dict, reference: dict | None = None, point: str = "") -> Figure:
    refs = (reference or {}).get("roles") or {}
    label = (reference or {}).get("label", "reference")
    roles = list(summary["roles"])
    fig = Figure(figsize=(max(6, 2.2 * len(roles)), 4))
    ax = fig.subplots()
    for i, role in enumerate(roles):
        bars = [("ours", summary["roles"][role], 1.0)] + ([(label, refs[role], 0.45)] if role in refs else [])
        for j, (name, table, alpha) in enumerate(bars):
            x = i + (j - (len(bars) - 1) / 2) * 0.38
            bottom, total = 0.0, table.get("trials") or 1
            for kind, color in KINDS.items():
                share = (table.get(kind) or 0) / total
                ax.bar(x, share, 0.36, bottom=bottom, color=color, alpha=alpha,
                       label=kind.replace("_", " ") if i == 0 and j == 0 else None)
                bottom += share
            ax.text(x, 1.02, f"{name}\n{table.get('trials', 0)}", ha="center", fontsize=8)
    ax.set_xticks(range(len(roles)))
    ax.set_xticklabels(roles)
    ax.set_ylim(0, 1.15)
    ax.set_ylabel("share of trials")
    ax.set_title("Outcomes per robot role" + (f" (solid: this study, pale: the {label})" if refs else "")
                 + (f"\n{point}" if point else ""))
    # beside the axes, not in them: every share up to 1 is a bar's, so no corner inside is free
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0)
    fig.tight_layout()
    return fig


def dwell_plot(rows: list[dict], out: Path | BinaryIO, reference: dict | None = None,
               roles: list[str] | None = None, point: str = "") -> Path | BinaryIO:
    """Per role with tagged states: the distribution of time per trial in each tag (dashed: the reference's
    means); `roles`: the report's order of the roles (others the rows name follow); `point`: the sweep
    point of the rows, for the title."""
    return save_png(dwell_figure(rows, reference, roles, point), out)


def dwell_roles(rows: list[dict], roles: list[str] | None = None) -> list[str]:
    """The roles with tagged time, one panel each: in `roles`' order (the report's), then any other the rows name."""
    tagged = {r["robot_role"] for r in rows if not r.get("error") and r.get("dwell_s")}
    return [role for role in dict.fromkeys([*(roles or ()), *(r["robot_role"] for r in rows)]) if role in tagged]


def dwell_figure(rows: list[dict], reference: dict | None = None, roles: list[str] | None = None,
                 point: str = "") -> Figure:
    refs = (reference or {}).get("roles") or {}
    roles = dwell_roles(rows, roles)
    ok = [r for r in rows if not r.get("error") and r.get("dwell_s")]
    by_role = {role: [r for r in ok if r["robot_role"] == role] for role in roles}
    palette = {tag: f"C{k}" for k, tag in enumerate(dict.fromkeys(  # a tag has one colour in every panel
        tag for role in roles for r in by_role[role] for tag in r["dwell_s"]))}
    fig = Figure(figsize=(4.5 * max(1, len(roles)), 3.6))
    axes = np.atleast_1d(fig.subplots(1, max(1, len(roles)), sharey=True))
    for ax, role in zip(axes, roles):
        mine = [r for r in rows if r["robot_role"] == role and not r.get("error")]
        tags = list(dict.fromkeys(tag for r in by_role[role] for tag in r["dwell_s"]))
        top = max([4.0] + [r["dwell_s"].get(tag, 0.0) for r in mine for tag in tags])
        bins = np.linspace(0, top, 25)
        ref = (refs.get(role) or {}).get("dwell_s") or {}
        for tag in tags:
            color = palette[tag]
            counts, _ = np.histogram([r["dwell_s"].get(tag, 0.0) for r in mine], bins)
            # hist's bars as one filled outline: the same picture, drawn a third faster than a patch per bin
            ax.stairs(counts, bins, fill=True, lw=0, alpha=0.6, label=tag, color=color)
            if tag in ref:
                ax.axvline(ref[tag], color=color, ls="--", lw=1)
        ax.set_title(f"{role}: time per trial" + (" (dashed: reference means)" if ref else ""), fontsize=9)
        ax.set_xlabel("s")
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))  # counts of trials
        ax.legend(fontsize=8)
    axes[0].set_ylabel("trials")
    if point:
        fig.suptitle(point, fontsize=10)
    fig.tight_layout()
    return fig


def projected_power(rec, layout, force_cols) -> np.ndarray:
    """Goal-projected power (F . u_i)(v . u_i) per goal i, u_i the unit vector from the tray to goal i."""
    x, y = rec.column("x"), rec.column("y")
    vx, vy = rec.column("vx"), rec.column("vy")
    fx, fy = force_cols
    out = []
    for gx, gy in layout.positions:
        dx, dy = gx - x, gy - y
        d = np.hypot(dx, dy)
        d[d < 1e-9] = 1.0
        ux, uy = dx / d, dy / d
        out.append((fx * ux + fy * uy) * (vx * ux + vy * uy))
    return np.array(out)


def example_plot(result, row: dict, out: Path | BinaryIO) -> Path | BinaryIO:
    """The paper's example-trial figure of `row`'s trial, re-run with every period recorded (`result`)."""
    return save_png(example_figure(result, row), out)


def example_figure(result, row: dict) -> Figure:
    rec, layout = result.recorder, result.layout
    t = rec.column("t") - (result.end.grasp_t or 0.0)
    human = projected_power(rec, layout, (rec.column("FH_x"), rec.column("FH_y")))
    robot = projected_power(rec, layout, (-rec.column("FR_x"), -rec.column("FR_y")))
    fig = Figure(figsize=(8, 10))
    axes = fig.subplots(5, 1, sharex=True, gridspec_kw={"height_ratios": [1, 1, 1, 1, 0.9]})
    swept = point_label(row.get("sweep") or {})  # the row's sweep point, "" without a sweep
    fig.suptitle(f"{row['robot_role']} robot (g_R = {row['robot_goal']}) vs {row['human']} human "
                 f"(g_H = {row['human_goal']}): tray on {row.get('tray_goal')}"
                 + (f"\nsweep point {swept}" if swept else ""), fontsize=10)
    for i in range(len(layout.positions)):
        axes[0].plot(t, human[i], label=f"g{i + 1}")
        axes[1].plot(t, robot[i], label=f"g{i + 1}")
    axes[0].set_ylabel("human\nprojected power [W]")
    axes[1].set_ylabel("robot\nprojected power [W]")
    axes[0].legend(fontsize=8, ncol=3)
    axes[2].plot(t, np.hypot(rec.column("Fact_x"), rec.column("Fact_y")), color="tab:purple")
    axes[2].plot(t, np.hypot(rec.column("Fref_x"), rec.column("Fref_y")), "--", color="tab:gray", lw=1)
    axes[2].set_ylabel("|F_act|, |F_ref| [N]")
    axes[3].plot(t, np.hypot(rec.column("Fstr_x"), rec.column("Fstr_y")), color="tab:red")
    p = result.parameters
    for name in ("F_C", "F_abort"):
        if name in p:
            axes[3].axhline(p[name], ls=":", color="k", lw=1)
            axes[3].text(t[0], p[name], f" {name}", fontsize=7, va="bottom")
    axes[3].set_ylabel("|F_str| [N]")
    states = rec.states
    axes[4].step(t, rec.column("state"), where="post", color="tab:purple")
    axes[4].set_yticks(range(len(states)))
    axes[4].set_yticklabels(states, fontsize=7)
    axes[4].set_xlabel("t after grasp [s]")
    for ax in axes:
        ax.axvline(0.0, color="tab:blue", lw=1)  # the grasp (second beep)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def splits_plot(analyses: list[dict], out: Path | BinaryIO, label: str = "reference",
                point: str = "") -> Path | BinaryIO:
    """Per robot role, its success and safety aborts over every split of its undetermined trials
    (runtime/study/splits.py), the range the reference's counts allow shaded, its counts as lines;
    `point`: the sweep point of the analyses, for the title."""
    return save_png(splits_figure(analyses, label, point), out)


def splits_figure(analyses: list[dict], label: str = "reference", point: str = "") -> Figure:
    fig = Figure(figsize=(5.2 * len(analyses), 3.8))
    axes = fig.subplots(1, len(analyses), squeeze=False)[0]
    for ax, a in zip(axes, analyses):
        h = [r["hard"] for r in a["curve"]]
        ax.axvspan(a["low"], a["high"], color="tab:blue", alpha=0.12, label=f"splits the {label}'s counts allow")
        ax.plot(h, [r["success"] for r in a["curve"]], color=KINDS["success"], label="success")
        ax.plot(h, [r["abort"] for r in a["curve"]], color=KINDS["abort"], label="safety abort")
        for key, kind in (("reference_success", "success"), ("reference_abort", "abort")):
            if a[key] is not None:
                ax.axhline(a[key], color=KINDS[kind], ls=":", lw=1, label=f"{label}: {kind.replace('_', ' ')}")
        ax.axvline(a["declared_hard"], color="gray", ls="--", lw=1, label="this study's split")
        ax.set_xlabel(f"hard humans among the {a['undetermined']} undetermined trials")
        ax.set_ylabel("trials")
        ax.set_title(f"{a['role']}: rows over the split")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    axes[-1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0)
    if point:
        fig.suptitle(point, fontsize=10)
    fig.tight_layout()
    return fig
