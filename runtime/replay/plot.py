"""A replay on one page: the recorded forces, then the recorded and the replayed state timelines on
one time axis (seconds from the grasp, as `--json` gives them), the divergence marked and what
follows it shaded as counterfactual; a resimulated continuation drawn as simulated."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure  # not pyplot: one file, no GUI state

DPI = 110


def _steps(ax, t, states, order, y_of, **style):
    ys = np.array([y_of[s] if s in y_of else np.nan for s in states], float)
    ax.step(t[:len(ys)], ys, where="post", **style)


def replay_figure(replay, simulated=None) -> Figure:
    rec = replay.recorded
    start = replay.result.grasp_s
    t = rec.t - start
    recorded_states = rec.states or []
    replayed = replay.states
    names = list(dict.fromkeys([*(s for s in recorded_states if s), *(s for s in replayed if s),
                                *(simulated.states if simulated is not None else [])]))
    y_of = {name: i for i, name in enumerate(names)}
    fig = Figure(figsize=(10, 4 + 0.22 * len(names)))
    ax_f, ax_s = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [1.3, 0.5 + 0.12 * len(names)]})
    chart = replay.result.behaviour
    if rec.states is None:
        verdict = "no recorded decisions to compare"
    else:
        verdict = "faithful" if replay.faithful else "diverged" if replay.divergence else "decided as recorded"
    fig.suptitle(f"{Path(str(rec.path)).name}: replay through {chart} ({verdict})")

    norm = lambda a: np.hypot(a[:, 0], a[:, 1]) if a is not None else None  # noqa: E731
    for label, values in (("|F_H| (recorded, raw)", norm(rec.human_wrench)), ("|F_R^S| (recorded, raw)", norm(rec.robot_wrench))):
        if values is not None:
            ax_f.plot(t, values, lw=0.8, label=label)
    recorded = rec.recorded or {}
    if "Fstr" in recorded:
        ax_f.plot(t, norm(recorded["Fstr"]), lw=1, label="|F_str| (recorded)")
    if "Fref" in recorded:
        ax_f.plot(t, norm(recorded["Fref"]), "--", color="tab:gray", label="|F_ref| recorded")
    mine = replay.result.recorder
    ax_f.plot(mine.column("t") - start, np.hypot(mine.column("Fref_x"), mine.column("Fref_y")), "--",
              color="tab:red", label="|F_ref| replay")
    ax_f.plot(mine.column("t") - start, np.hypot(mine.column("Fact_x"), mine.column("Fact_y")),
              color="tab:red", lw=0.8, label="|F_act| replay")
    if simulated is not None:
        sim = simulated.result.recorder
        ax_f.plot(sim.column("t") - start, np.hypot(sim.column("Fstr_x"), sim.column("Fstr_y")), ":",
                  color="tab:purple", label="|F_str| simulated")
    ax_f.set_ylabel("force [N]")
    ax_f.legend(loc="upper left", fontsize=7, ncol=3)

    if recorded_states:
        _steps(ax_s, t, recorded_states, names, y_of, color="k", lw=2.5, alpha=0.5, label="recorded")
    _steps(ax_s, mine.column("t") - start, replayed, names, y_of, color="tab:red", lw=1.2, label="replay")
    if simulated is not None:
        _steps(ax_s, simulated.result.recorder.column("t") - start, simulated.states, names, y_of,
               color="tab:purple", lw=1.2, ls=":", label="simulated (closed loop)")
    ax_s.set_yticks(range(len(names)), names, fontsize=7)
    ax_s.set_xlabel("time from the grasp [s]")
    ax_s.legend(loc="upper left", fontsize=7)
    if replay.divergence is not None:
        at = replay.divergence.t - start
        end = max(t[-1], at)
        for ax in (ax_f, ax_s):
            ax.axvline(at, color="tab:red", lw=1)
            ax.axvspan(at, end, color="tab:red", alpha=0.07)
        ax_s.annotate("divergence: counterfactual after", (at, len(names) - 0.5), fontsize=7, color="tab:red",
                      xytext=(4, 0), textcoords="offset points", va="top")
    fig.tight_layout()
    return fig


def plot_replay(replay, path, simulated=None) -> None:
    replay_figure(replay, simulated).savefig(path, dpi=DPI)
