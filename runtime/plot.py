"""A trial on one page: tray path, pose, forces and the active state over time."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot_trial(result, path: str | Path, marks=()) -> None:
    """`marks`: (t, label) pairs drawn as red lines on every time axis (a property's violation)."""
    rec = result.recorder
    t = rec.column("t")
    fig, axes = plt.subplots(4, 1, figsize=(9, 11), gridspec_kw={"height_ratios": [2.2, 1, 1.3, 0.9]})
    fig.suptitle(f"{result.name}: {result.behaviour} -> {result.outcome} ({result.duration_s:.2f} s)")

    ax = axes[0]
    ax.plot(rec.column("x"), rec.column("y"), color="k", lw=1.5, label="tray centre")
    layout = result.layout
    for i, (gx, gy) in enumerate(layout.positions):
        style = "tab:red" if i == result.robot_goal_index else "tab:gray"
        ax.add_patch(plt.Circle((gx, gy), layout.site_radius, color=style, alpha=0.3))
        ax.annotate(f"g{i + 1}", (gx, gy), ha="center", va="center")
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

    ax = axes[3]
    states = rec.states
    ax.step(t, rec.column("state"), where="post", color="tab:purple")
    ax.set_yticks(range(len(states)))
    ax.set_yticklabels(states, fontsize=8)
    intent = rec.column("intent")
    ax2 = ax.twinx()
    ax2.plot(t, intent, ".", ms=1, color="tab:orange")
    ax2.set_yticks([-1] + list(range(len(layout.positions))))
    ax2.set_yticklabels(["idle"] + [f"g{i + 1}" for i in range(len(layout.positions))], fontsize=8)
    ax2.set_ylabel("intent", color="tab:orange")
    ax.set_xlabel("t [s]")
    ax.set_title("active state (purple) and recognised intent (orange)", fontsize=9)

    for ax in axes[1:]:
        ax.grid(alpha=0.3)
        for t_mark, label in marks:
            ax.axvline(t_mark, color="red", lw=1.2, ls=":", label=label)
    for t_mark, label in marks:
        axes[1].annotate(label, (t_mark, 1.0), xycoords=("data", "axes fraction"), color="red", fontsize=8,
                         ha="right", va="top", rotation=90)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
