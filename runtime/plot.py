"""A trial on one page: tray path, pose, forces, the active state and the recognised intent over time.

Every time axis is the trial's time as `proactive run --json` gives it: seconds from the grasp
(the recording's `t` less `grasp_s`; the hold before it is negative), so the title's duration,
the axis and the JSON's `duration_s` and `transitions` are one quantity.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure  # not pyplot: one file, no GUI state
from matplotlib.patches import Circle

DPI = 110


def trial_figure(result, marks=()) -> Figure:
    """The figure `plot_trial` saves; `marks`: (t on the loop's clock, label), drawn as red lines."""
    rec, layout = result.recorder, result.layout
    grasp = result.end.grasp_t or 0.0
    t = rec.column("t") - grasp
    states = rec.states
    goals = [f"g{i + 1}" for i in range(len(layout.positions))]
    fig = Figure(figsize=(9, 12))
    axes = fig.subplots(5, 1, gridspec_kw={"height_ratios": [2.2, 1, 1.3, 0.35 + 0.12 * len(states),
                                                             0.35 + 0.12 * (len(goals) + 1)]})
    for ax in axes[2:]:
        ax.sharex(axes[1])
    fig.suptitle(f"{result.name}: {result.behaviour} -> {result.outcome} ({t[-1]:.2f} s from the grasp)")

    ax = axes[0]
    ax.plot(rec.column("x"), rec.column("y"), color="k", lw=1.5, label="tray centre")
    for i, (gx, gy) in enumerate(layout.positions):
        style = "tab:red" if i == result.robot_goal_index else "tab:gray"
        ax.add_patch(Circle((gx, gy), layout.site_radius, color=style, alpha=0.3))
        ax.annotate(goals[i], (gx, gy), ha="center", va="center")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("path (robot goal in red)")

    ax = axes[1]
    ax.plot(t, rec.column("x"), label="x [m]")
    ax.plot(t, rec.column("y"), label="y [m]")
    ax.plot(t, rec.column("yaw"), label="yaw [rad]")
    ax.set_ylabel("pose")
    ax.legend(loc="upper left", fontsize=8)

    ax = axes[2]
    norm = lambda a, b: np.hypot(rec.column(a), rec.column(b))  # noqa: E731
    ax.plot(t, norm("FH_x", "FH_y"), label="|F_H|")
    ax.plot(t, norm("FR_x", "FR_y"), label="|F_R|")
    ax.plot(t, norm("Fstr_x", "Fstr_y"), label="|F_str|")
    ax.plot(t, norm("Fref_x", "Fref_y"), "--", label="|F_ref|")
    ax.plot(t, norm("Fact_x", "Fact_y"), label="|F_act|")
    ax.set_ylabel("force [N]")
    ax.legend(loc="upper left", fontsize=8, ncol=5)

    # the active state and the recognised intent each on rows of their own axes: a goal is no state
    ax = axes[3]
    ax.step(t, rec.column("state"), where="post", color="tab:purple")
    ax.set_yticks(range(len(states)), states, fontsize=8)
    ax.set_ylim(-0.5, len(states) - 0.5)
    ax.set_title("active state", fontsize=9)

    ax = axes[4]
    ax.plot(t, rec.column("intent"), ".", ms=1.5, color="tab:orange")
    ax.set_yticks(range(-1, len(goals)), ["idle", *goals], fontsize=8)
    ax.set_ylim(-1.5, len(goals) - 0.5)
    ax.set_title("recognised intent", fontsize=9)
    ax.set_xlabel("t from the grasp [s]")

    for ax in axes[1:]:
        ax.grid(alpha=0.3)
        ax.axvline(0.0, color="tab:blue", lw=1)  # the grasp: the trial's start
        for t_mark, label in marks:
            ax.axvline(t_mark - grasp, color="red", lw=1.2, ls=":", label=label)
        if ax is not axes[-1]:
            ax.tick_params(labelbottom=False)
    # the lines' names above the pose axes, where no legend can cover them (the legend sits at the grasp)
    axes[1].annotate("grasp", (0.0, 1.0), xycoords=("data", "axes fraction"), color="tab:blue", fontsize=8,
                     ha="center", va="bottom", annotation_clip=False)
    for t_mark, label in marks:
        axes[1].annotate(label, (t_mark - grasp, 1.0), xycoords=("data", "axes fraction"), color="red", fontsize=8,
                         ha="center", va="bottom", annotation_clip=False)
    fig.tight_layout()
    return fig


def plot_trial(result, path: str | Path, marks=()) -> None:
    """The trial's figure saved to `path` (its suffix the format); `marks`: (t on the loop's clock, label)
    pairs drawn as red lines on every time axis (a property's violation)."""
    fig = trial_figure(result, marks)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
