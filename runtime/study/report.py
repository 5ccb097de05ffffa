"""A study's answer: per robot role, how its trials were judged, with a reference beside it only
where the study config declares one (`reference:`, e.g. the paper's table in specs/studies/paper.yaml).

Every row counts: a role's trials are its success, failure, safety abort, stalemate, not judged
and error rows, so the roles add up to the rows of results.jsonl. Classes and reasons are the
charts' (`outcomes:`, read by runtime/outcome.py); a failure's cause is the human's mistake if it
made one (it swapped goals, it was indecisive), else the reason of the rule that judged it.
Tagged time is the mean per trial of the time in states carrying each tag (`tags:`); a switch is
one agreement <-> disagreement transition.

What the data can and cannot say: each pairing (robot role x human commitment x same or different
goals) has its own row, with a ceiling where a chart's success needs the robot's goal against a
simulated hard human heading elsewhere, who never gives up (plant/humans); the recogniser is scored
for goal identity and for conflict detection apart, and the paper's passive-test-set accuracy is
shown as what it is, beside the simulated passive test set's.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import numpy as np

from proactive_hri.config import wording

from ..files import write_atomic
from . import rests_on, splits

CLASSES = ("success", "failure", "abort", "stalemate")
COLUMNS = (*CLASSES, "not_judged", "errors")  # every row is in exactly one
HUMANS = ("none", "soft", "hard")
MISTAKES = {"goal_swap": "goal swap", "indecisive": "indecision"}  # human mistakes, in the order they explain a failure


def failure_cause(row: dict) -> str:
    mistakes = row.get("human_mistakes") or []
    for event, cause in MISTAKES.items():
        if event in mistakes:
            return cause
    return row.get("reason") or f"other ({row.get('outcome')})"


def column_of(row: dict) -> str:
    if row.get("error"):
        return "errors"
    return row.get("class") or "not_judged"


RELATIONS = ("same goal", "different goals", "human has no goal", "robot has no goal")


def relation(row: dict) -> str:
    if not row.get("robot_goal"):
        return "robot has no goal"
    if not row.get("human_goal"):
        return "human has no goal"
    return "same goal" if row["robot_goal"] == row["human_goal"] else "different goals"


def ceiling(human: str, rel: str, trials: int, goals: frozenset | None) -> int | None:
    """Most successes a pairing's trials can have, where the data bound it: a simulated hard human
    never gives up its goal, so a chart whose success needs the tray on the robot's goal cannot
    succeed against one heading elsewhere (but through the human's own mistake). None: unbounded."""
    if human == "hard" and rel == "different goals" and goals and not goals & {"human", "any"}:
        return 0
    return None


def _ratio(correct: int, judged: int) -> float | None:
    return round(correct / judged, 4) if judged else None


def _recogniser(rows: list[dict]) -> dict:
    n = {k: sum(r.get(k, 0) for r in rows) for k in ("intent_correct", "intent_judged", "conflict_correct", "conflict_judged")}
    return {"goal_identity": _ratio(n["intent_correct"], n["intent_judged"]), "goal_samples": n["intent_judged"],
            "conflict_detection": _ratio(n["conflict_correct"], n["conflict_judged"]), "conflict_samples": n["conflict_judged"]}


def _mean(values: list) -> float | None:
    return round(sum(values) / len(values), 3) if values else None


SWITCH_BINS = ("0", "1", "2", "3+")


def _quartiles(values: list[float]) -> list[float] | None:
    if not values:
        return None
    return [round(float(q), 3) for q in np.percentile(values, [25, 50, 75])]


def distributions(run: list[dict], tags: list[str], commits: set | None) -> dict:
    """What the means hide, over one role's rows that ran: trials by their number of switches (0, 1, 2,
    3 or more), the quartiles over trials of each tag's mean episode (a trial's seconds in the tag over
    its visits: its one episode's length where it had one), how many trials ended in a commit (a final
    state inside an included chart, KCG in the shipped ones: `commits` are the role's included states)
    and how many ended on a goal site outside one, still negotiating."""
    counts = Counter(SWITCH_BINS[min(r["switches"], 3)] for r in run if "switches" in r)
    out = {"switches": {b: counts.get(b, 0) for b in SWITCH_BINS} if {"agreement", "disagreement"} <= set(tags) else None,
           "episode_quartiles_s": {tag: _quartiles([r["dwell_s"].get(tag, 0.0) / r["visits"][tag] for r in run
                                                    if (r.get("visits") or {}).get(tag)]) for tag in tags}}
    if commits is not None:
        top = [(r.get("final_state") or "").split(".")[0] for r in run]
        out["reached_commit"] = sum(1 for t in top if t in commits)
        out["on_site_negotiating"] = sum(1 for r, t in zip(run, top) if t not in commits and r.get("outcome") == "on_goal_site")
    return out


def summarise_rows(rows: list[dict], roles: list[str], success_goals: dict | None = None,
                   commits: dict | None = None) -> dict:
    """The tables of one grid point from its rows; `roles` in the report's order (a role only the
    rows name is appended, so no row is ever left out); `success_goals`: role -> commitment -> where
    a success may end (runtime/study/config.py), for the pairings' ceilings; `commits`: role -> the
    names of its chart's states that include another chart (`distributions`)."""
    roles = list(dict.fromkeys([*roles, *(r["robot_role"] for r in rows)]))
    ok = [r for r in rows if not r.get("error")]
    out = {"trials": len(rows), "errors": len(rows) - len(ok), "roles": {}}
    for role in roles:
        mine = [r for r in rows if r["robot_role"] == role]
        run = [r for r in mine if not r.get("error")]
        counts = Counter(column_of(r) for r in mine)
        tags = list(dict.fromkeys(tag for r in run for tag in (r.get("dwell_s") or {})))
        summary = {"trials": len(mine), **{c: counts.get(c, 0) for c in COLUMNS},
                   "causes": dict(Counter(failure_cause(r) for r in run if r.get("class") == "failure")),
                   "not_judged_reasons": dict(Counter(r.get("reason") for r in run if r.get("class") is None)),
                   "by_human": {h: {"trials": sum(1 for r in run if r["human"] == h),
                                    "success": sum(1 for r in run if r["human"] == h and r.get("success"))}
                                for h in HUMANS},
                   "dwell_s": {tag: _mean([r["dwell_s"].get(tag, 0.0) for r in run]) for tag in tags},
                   "episode_s": {tag: _per_episode(run, tag) for tag in tags},
                   "switches": _mean([r["switches"] for r in run]) if {"agreement", "disagreement"} <= set(tags) else None,
                   "goals_differ": {}, "pairings": [], "recogniser": _recogniser(run),
                   "distributions": distributions(run, tags, (commits or {}).get(role))}
        goals = (success_goals or {}).get(role) or {}
        for h in HUMANS:
            for rel in RELATIONS:
                group = [r for r in mine if r["human"] == h and relation(r) == rel]
                if group:
                    n = Counter(column_of(r) for r in group)
                    summary["pairings"].append({"human": h, "goals": rel, "trials": len(group),
                                                **{c: n.get(c, 0) for c in COLUMNS},
                                                "ceiling": ceiling(h, rel, len(group), goals.get(h))})
        bounded = [g for g in summary["pairings"] if g["ceiling"] is not None]
        summary["success_ceiling"] = (len(mine) - sum(g["trials"] - g["ceiling"] for g in bounded)) if bounded else None
        for h in HUMANS:
            differ = [r for r in run if r["human"] == h and r.get("robot_goal") and r.get("human_goal")
                      and r["robot_goal"] != r["human_goal"]]
            if differ:
                going = [r for r in differ if r.get("class") not in ("abort", "stalemate")]
                summary["goals_differ"][h] = {
                    "trials": len(differ),
                    "robot_goal": sum(1 for r in going if r.get("tray_goal") == r["robot_goal"]),
                    "human_goal": sum(1 for r in going if r.get("tray_goal") == r["human_goal"]),
                }
        out["roles"][role] = summary
    out["recogniser"] = _recogniser(ok)
    out["intent_accuracy"], out["intent_samples"] = out["recogniser"]["goal_identity"], out["recogniser"]["goal_samples"]
    return out


# ---------------------------------------------------------------- markdown


def _pct(n: int | None, total: int | None) -> str:
    if n is None:
        return "–"
    return f"{n} ({100 * n / total:.0f} %)" if total else f"{n}"


def _ref(text: str, theirs, shown: bool) -> str:
    """`text (theirs)` where the study's reference gives this number, else `text`."""
    return f"{text} ({theirs})" if shown else text


SIMULATED = "simulated"  # the label of the comparison column (`--compare SIMDIR`)


def _beside(mine: list[str], theirs: list[str] | None) -> list[str]:
    """Each of this study's cells followed by its simulated one (with `--compare`), else as they are."""
    if theirs is None:
        return mine
    return [cell for pair in zip(mine, theirs) for cell in pair]


def _heads(heads: list[str], compared: bool) -> list[str]:
    return _beside(heads, [f"{h}, {SIMULATED}" for h in heads] if compared else None)


def _role_cells(o: dict, p: dict | None) -> list[str]:
    """A role's row of the outcomes table, `p` its reference (None: none)."""
    has = p is not None

    def cell(key):
        mine = str(o[key]) if key in ("trials", "not_judged", "errors") else _pct(o[key], o["trials"])
        if not has or key in ("not_judged", "errors"):
            return mine
        theirs = p.get(key)
        return _ref(mine, "–" if theirs is None else (str(theirs) if key == "trials" else _pct(theirs, p.get("trials"))), True)

    causes = ", ".join(f"{k} {v}" for k, v in sorted(o["causes"].items())) or "–"
    if has:
        causes = _ref(causes, ", ".join(f"{k} {v}" for k, v in (p.get("causes") or {}).items()) or "–", True)
    return [cell("trials"), cell("success"), cell("failure"), cell("abort"), cell("stalemate"), cell("not_judged"),
            cell("errors"), causes]


def _role_table(s: dict, reference: dict, behaviours: dict, sim: dict | None = None) -> list[str]:
    refs = reference.get("roles") or {}
    heads = _heads(["trials", "success", "failure", "safety abort", "stalemate", "not judged", "errors",
                    "causes of failure"], sim is not None)
    lines = ["| robot role | chart | " + " | ".join(heads) + " |", "|---" * (len(heads) + 2) + "|"]
    for role, o in s["roles"].items():
        cells = _role_cells(o, refs.get(role))
        if sim is not None:
            theirs = sim["roles"].get(role)
            cells = _beside(cells, _role_cells(theirs, None) if theirs else ["–"] * len(cells))
        lines.append(f"| {role} | {behaviours.get(role, role)} | " + " | ".join(cells) + " |")
    return lines


def _not_judged(s: dict, sim: dict | None = None) -> list[str]:
    lines = []
    for role, o in s["roles"].items():
        theirs = (sim["roles"].get(role) or {}).get("not_judged_reasons", {}) if sim is not None else {}
        for reason in dict.fromkeys([*o["not_judged_reasons"], *theirs]):
            lines.append(f"- {role}: {wording.counted(o['not_judged_reasons'].get(reason, 0), 'trial')} {reason}"
                         + (f" ({SIMULATED}: {theirs.get(reason, 0)})" if sim is not None else ""))
    return (["Not judged:", "", *lines, ""]) if lines else []


def _by_human_cells(o: dict | None) -> list[str]:
    if o is None:
        return ["–"] * len(HUMANS)
    return [_pct(b["success"], b["trials"]) + f" of {b['trials']}" if b["trials"] else "–"
            for b in (o["by_human"][h] for h in HUMANS)]


def _by_human(s: dict, sim: dict | None = None) -> list[str]:
    heads = _heads([f"human: {h}" for h in HUMANS], sim is not None)
    lines = ["Success by the human's commitment:", "", "| robot role | " + " | ".join(heads) + " |",
             "|---" * (len(heads) + 1) + "|"]
    for role, o in s["roles"].items():
        cells = _beside(_by_human_cells(o), None if sim is None else _by_human_cells(sim["roles"].get(role)))
        lines.append(f"| {role} | " + " | ".join(cells) + " |")
    return lines + [""]


def _goals_differ(s: dict, reference: dict, sim: dict | None = None) -> list[str]:
    refs = reference.get("roles") or {}
    rows = []
    for role, o in s["roles"].items():
        theirs = (sim["roles"].get(role) or {}).get("goals_differ", {}) if sim is not None else {}
        for human in dict.fromkeys([*o["goals_differ"], *theirs]):
            g = o["goals_differ"].get(human)
            p = ((refs.get(role) or {}).get("goals_differ") or {}).get(human)
            has = p is not None
            cells = ["–"] * 3 if g is None else [
                _ref(str(g["trials"]), p and p["trials"], has),
                _ref(_pct(g["robot_goal"], g["trials"]), p and _pct(p.get("robot_goal"), p["trials"]), has),
                _ref(_pct(g["human_goal"], g["trials"]), p and _pct(p.get("human_goal"), p["trials"]), has)]
            if sim is not None:
                t = theirs.get(human)
                cells = _beside(cells, ["–"] * 3 if t is None else [
                    str(t["trials"]), _pct(t["robot_goal"], t["trials"]), _pct(t["human_goal"], t["trials"])])
            rows.append(f"| {role} | {human} | " + " | ".join(cells) + " |")
    if not rows:
        return []
    heads = _heads(["trials", "robot's goal", "human's goal"], sim is not None)
    return ["## When the goals differed: whose goal won", "",
            "| robot role | human | " + " | ".join(heads) + " |", "|---" * (len(heads) + 2) + "|", *rows, ""]


def _pairing_cells(g: dict | None) -> list[str]:
    if g is None:
        return ["–"] * 5
    return [str(g["trials"]), *(_pct(g[c], g["trials"]) for c in ("success", "failure", "abort", "stalemate"))]


def _pairings(s: dict, reference: dict, sim: dict | None = None) -> list[str]:
    heads = [*_heads(["trials", "success", "failure", "safety abort", "stalemate"], sim is not None), "success at most"]
    lines = ["## Outcomes per pairing, and what bounds them", "",
             "| robot role | human | goals | " + " | ".join(heads) + " |", "|---" * (len(heads) + 3) + "|"]
    notes = []
    for role, o in s["roles"].items():
        simulated = {(t["human"], t["goals"]): t for t in ((sim or {}).get("roles", {}).get(role) or {}).get("pairings", [])}
        for g in o["pairings"]:
            cap = "–" if g["ceiling"] is None else f"**{g['ceiling']}**"
            cells = _beside(_pairing_cells(g), None if sim is None else _pairing_cells(simulated.get((g["human"], g["goals"]))))
            lines.append(f"| {role} | {g['human']} | {g['goals']} | " + " | ".join([*cells, cap]) + " |")
        if o.get("success_ceiling") is not None:
            theirs = ((reference.get("roles") or {}).get(role) or {}).get("success")
            notes.append(f"- {role}: success in at most {_pct(o['success_ceiling'], o['trials'])} of its {o['trials']} "
                         f"trials, given simulated hard humans who never give up (an assumption) and this split" + (f" ({theirs} in the {reference.get('label', 'reference')}'s)" if theirs is not None else ""))
    if not any(o["pairings"] for o in s["roles"].values()):
        return []
    if notes:  # a ceiling bounds some pairing: say why, and (with a reference) what that means for comparing
        why = ("Success at most: a simulated hard human never gives up its goal (plant/humans), so where the chart's "
               "success needs the tray on the robot's goal and the hard human heads elsewhere, no controller succeeds "
               "(but through the human's own mistake, a goal swap).")
        if reference.get("roles"):
            label = reference.get("label", "reference")
            why += (f" The study config decides how many such trials there are, so a role's success compares with the "
                    f"{label}'s only as far as its split of human commitments is the {label}'s: the split's section shows "
                    f"the role over every split the {label}'s counts allow.")
        lines += ["", why, "", *notes]
    return lines + [""]


def _recogniser_cells(o: dict | None) -> list[str]:
    def pct(value):
        return "n/a" if value is None else f"{100 * value:.1f} %"

    if o is None:
        return ["–"] * 4
    c = o["recogniser"]
    return [pct(c["goal_identity"]), str(c["goal_samples"]), pct(c["conflict_detection"]), str(c["conflict_samples"])]


def _recogniser_lines(s: dict, label: str, theirs: float | None, passive_test: float | None,
                      sim: dict | None = None) -> list[str]:
    heads = _heads(["goal identity", "samples", "conflict detection", "samples"], sim is not None)
    lines = ["## Intent recognition during the study", "",
             "| robot role | " + " | ".join(heads) + " |", "|---" * (len(heads) + 1) + "|"]
    for role, o in [*s["roles"].items(), ("all", s)]:
        other = None if sim is None else (sim if role == "all" else sim["roles"].get(role))
        cells = _beside(_recogniser_cells(o), None if sim is None else _recogniser_cells(other))
        lines.append(f"| {role} | " + " | ".join(cells) + " |")
    lines += ["", "Over the samples where the human actively leads toward a goal and the recogniser is not idle. Goal "
              "identity: the recognised goal is the one the human heads for. Conflict detection (trials with a robot "
              "goal): the reading differs from the robot's goal exactly when the human's heading does, which is what "
              "the agreement-disagreement cycle acts on; a wrong goal of the two others still detects the conflict."]
    if theirs is not None or passive_test is not None:
        lines += ["", "Not comparable with these: the recogniser's accuracy on a passive test set (the robot passive, the "
                  "human moving the tray to one goal)"
                  + (f", {100 * theirs:.2f} % in the {label}'s, with people" if theirs is not None else "")
                  + (f"; {100 * passive_test:.1f} % on the simulated passive test set of the shipped model, so the "
                     f"simulated passive trials are easier than people's" if passive_test is not None else "") + "."]
    return lines + [""]


def passive_test_accuracy() -> float | None:
    """The shipped intent model's accuracy on its simulated passive test set (runtime/intent/models)."""
    from ..intent.factory import DEFAULT_MODEL

    try:
        return float(json.loads(DEFAULT_MODEL.read_text())["scores"]["test"]["accuracy"])
    except (OSError, KeyError, TypeError, ValueError):
        return None


def _per_episode(rows: list[dict], tag: str) -> float | None:
    """Mean length of an episode of `tag`: the seconds the rows spent in it over the times it
    became active (None without a visit, or for rows recorded before visits were counted)."""
    counted = [r for r in rows if "visits" in r]
    visits = sum(r["visits"].get(tag, 0) for r in counted)
    return sum(r["dwell_s"].get(tag, 0.0) for r in counted) / visits if visits else None


def _tag_cells(o: dict | None, tags: list[str], p: dict) -> list[str]:
    """A role's time per tag, per trial then per episode, and its switches; `p` its reference ({}: none)."""
    cells = []
    for key in ("dwell_s", "episode_s"):
        ref = p.get(key) or {}
        for tag in tags:
            mine = ((o or {}).get(key) or {}).get(tag)
            text = "–" if mine is None else f"{mine:.2f}"
            cells.append(_ref(text, ref.get(tag), tag in ref))
    switches = "–" if o is None or o["switches"] is None else f"{o['switches']:.2f}"
    cells.append(_ref(switches, p.get("switches"), "switches" in p))
    return cells


def _tagged(s: dict, reference: dict, sim: dict | None = None) -> list[str]:
    refs = reference.get("roles") or {}
    both = [s] if sim is None else [s, sim]
    tags = list(dict.fromkeys(tag for summary in both for o in summary["roles"].values() for tag in o["dwell_s"]))
    if not tags:
        return []
    heads = _heads([*(f"{t} s per trial" for t in tags), *(f"{t} s per episode" for t in tags), "switches per trial"],
                   sim is not None)
    lines = ["## Time in tagged states and switches", "",
             "Per trial: the mean over the role's trials of the seconds each spent in the tag (0 for a trial that "
             "never entered it). Per episode: the seconds in the tag over the number of times it became active, "
             "the mean length of one stay.", "",
             "| robot role | " + " | ".join(heads) + " |", "|---" * (len(heads) + 1) + "|"]
    for role, o in s["roles"].items():
        other = None if sim is None else sim["roles"].get(role)
        if not o["dwell_s"] and not (other or {}).get("dwell_s"):
            continue
        cells = _tag_cells(o, tags, refs.get(role) or {})
        if sim is not None:
            cells = _beside(cells, _tag_cells(other, tags, {}))
        lines.append(f"| {role} | " + " | ".join(cells) + " |")
    return lines + [""]


def _distribution_cells(o: dict, tags: list[str], p: dict) -> list[str]:
    d = o.get("distributions") or {}
    switches = d.get("switches")
    ref = (p.get("switch_counts") or {})
    if switches is None:
        cells = ["–"]
    else:
        mine = " / ".join(str(switches[b]) for b in SWITCH_BINS)
        cells = [_ref(mine, " / ".join(str(ref.get(b, "–")) for b in SWITCH_BINS), bool(ref))]
    means = p.get("episode_s") or {}
    for tag in tags:
        q = (d.get("episode_quartiles_s") or {}).get(tag)
        text = "–" if q is None else f"{q[0]:.2f} / {q[1]:.2f} / {q[2]:.2f}"
        cells.append(_ref(text, f"mean {means.get(tag)}", tag in means))
    cells += [str(d.get("reached_commit", "–")), str(d.get("on_site_negotiating", "–")),
              str(o.get("stalemate", 0)), str(o.get("abort", 0))]
    return cells


def _distributions(s: dict, reference: dict, sim: dict | None = None) -> list[str]:
    refs = reference.get("roles") or {}
    tags = [t for t in ("agreement", "disagreement")
            if any(t in (o.get("distributions") or {}).get("episode_quartiles_s", {}) for o in s["roles"].values())]
    rows = [(role, o) for role, o in s["roles"].items() if (o.get("distributions") or {}).get("switches") is not None]
    if not rows:
        return []
    label = reference.get("label", "reference")
    heads = _heads(["trials", "switches per trial: trials with 0 / 1 / 2 / 3+",
                    *(f"{t} per episode, s: quartiles" for t in tags), "reached a commit (KCG)",
                    "ended on a site, negotiating", "stalemate", "safety abort"], sim is not None)
    theirs = bool(refs)
    lines = ["## Distributions beside the means", "",
             "Switches: how many trials made 0, 1, 2 and 3 or more"
             + (f" (the {label}'s beside them where its text states or implies them, with the sentence in the config's "
                f"`reference:`)" if theirs else "") + ". Episodes: the quartiles (25 % / median / 75 %) over the trials "
             "that entered the state of its mean episode there (the seconds in it over the times it became active)"
             + (f", beside the {label}'s mean" if theirs else "") + ". A commit: the trial ended inside an included "
             "chart (KCG); on a site, negotiating: it ended on a goal site before any commit.", "",
             "| robot role | " + " | ".join(heads) + " |", "|---" * (len(heads) + 1) + "|"]
    for role, o in rows:
        cells = [str(o["trials"]), *_distribution_cells(o, tags, refs.get(role) or {})]
        if sim is not None:
            theirs = sim["roles"].get(role)
            cells = _beside(cells, [str(theirs["trials"]), *_distribution_cells(theirs, tags, {})] if theirs
                            else ["–"] * len(cells))
        lines.append(f"| {role} | " + " | ".join(cells) + " |")
    return lines + [""]


def point_label(point: dict) -> str:
    """A sweep point as the report and its figures name it: `hard.agree_hold = 0.3, common.F_C = 16`."""
    return ", ".join(f"{k} = {v}" for k, v in point.items())


SWEPT = ("success", "failure", "abort", "stalemate")  # a sweep's columns per role: every class a chart gives


def _sweep_cells(s: dict | None, roles: list[str]) -> list[str]:
    if s is None:
        return ["–"] * (len(roles) * len(SWEPT) + 1)
    return [*(_pct(s["roles"][role][kind], s["roles"][role]["trials"]) if role in s["roles"] else "–"
              for role in roles for kind in SWEPT), str(s["errors"])]


def _sweep(summaries: list[tuple[dict, dict]], compare: list[tuple[dict, dict]] | None = None) -> list[str]:
    roles = list(summaries[0][1]["roles"])
    heads = _heads([*(f"{role} {kind}" for role in roles for kind in SWEPT), "errors"], compare is not None)
    lines = ["## Sweep", "", "| point | " + " | ".join(heads) + " |", "|---" * (len(heads) + 1) + "|"]
    for i, (point, s) in enumerate(summaries):
        label = point_label(point)
        cells = _beside(_sweep_cells(s, roles), None if compare is None else _sweep_cells(compare[i][1], roles))
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines + [""]


def _session_head(session: dict, rows: int) -> list[str]:
    """A robot study's head: how much of the plan has rows (plainly partial if not all), what was
    skipped and why, and each session."""
    planned = session["planned"]
    lines = [f"**A robot study** (plant `{session.get('plant', 'ur')}`): "
             + (f"all {planned} planned trials have a row." if rows >= planned else
                f"{rows} of {planned} planned trials have a row. **Partial**: the other {planned - rows} have none "
                f"(yet), and every figure below counts only the {rows} that do."), ""]
    skipped = session.get("skipped") or []
    if skipped:
        lines += [f"Skipped ({len(skipped)}, no row):", "",
                  *(f"- {s['id']}: {s.get('reason') or 'no reason given'}" for s in skipped), ""]
    sessions = session.get("sessions") or []
    if sessions:
        lines += ["| session | subject | start | host | hardware |", "|---|---|---|---|---|",
                  *(f"| {k} | {s.get('subject', '–')} | {s.get('start', '–')} | {s.get('host', '–')} | "
                    f"{str(s.get('hardware') or '–')[:12]} |" for k, s in enumerate(sessions, start=1)), ""]
    return lines


def _compare_head(summaries: list[tuple[dict, dict]], compare: list[tuple[dict, dict]]) -> list[str]:
    mine = sum(s["trials"] for _, s in summaries)
    theirs = sum(s["trials"] for _, s in compare)
    line = (f"Beside each figure, in a column labelled *{SIMULATED}*: the same figure over the simulated study's "
            f"rows of the same {mine} trials (the same trial ids of the same plan).")
    if theirs < mine:
        line += f" Only {theirs} of them have a simulated row: the {SIMULATED} column counts those."
    return [line, ""]


def markdown(config, summaries: list[tuple[dict, dict]], plots: list[str], rows: int | None = None,
             digest: str | None = None, passive_test: float | None = None, *, recordings: list[str] = (),
             compare: list[tuple[dict, dict]] | None = None, session: dict | None = None,
             assumptions: list[dict] | None = None, splits_of: list[dict] | None = None) -> str:
    """`summaries`: (sweep point, summary) per grid point; `rows`: how many verified rows they count;
    `digest`: of every input of the study (runtime/study/inputs.py), else of the study file;
    `passive_test`: the intent model's accuracy on its simulated passive test set; `recordings`: the
    example trials' recordings (runtime/study/figures.py); `compare`: the simulated study's
    (point, summary) over the same trial ids, per grid point, for a column beside each figure;
    `session`: a robot study's sessions (`write_report`); `assumptions`: what the results rest on
    (runtime/study/rests_on.py); `splits_of`: the first point's role-split analyses (runtime/study/splits.py)."""
    reference = config.reference or {}
    label = reference.get("label", "reference")
    counted = "one per counted trial" if session is not None else "one per planned trial"
    lines = [f"# Study {config.name}", "", config.raw.get("doc", "") or "", "",
             f"Config `{config.path}` ({'inputs digest ' + digest if digest else 'digest ' + config.digest}), seed {config.seed}, "
             f"{wording.counted(config.subjects, 'subject')} × {wording.counted(config.trials_per_subject, 'trial')}"
             + (f", {len(summaries)} sweep points" if len(summaries) > 1 else "") + ".",
             "", *([f"Built from {wording.counted(rows, 'verified row')} of results.jsonl, {counted}.", ""]
                   if rows is not None else [])]
    if session is not None:
        lines += _session_head(session, rows if rows is not None else sum(s["trials"] for _, s in summaries))
    if reference.get("roles") or "intent_accuracy" in reference:
        lines += [f"Numbers in parentheses are the {label}'s" + (f" ({reference['doc']})" if reference.get("doc") else "")
                  + ".", ""]
    if compare is not None:
        lines += _compare_head(summaries, compare)
    if len(summaries) > 1:
        lines += _sweep(summaries, compare)
    for i, (point, s) in enumerate(summaries):
        sim = None if compare is None else compare[i][1]
        if len(summaries) > 1:
            lines += [f"## Point: {point_label(point)}", ""]
        lines += ["## Outcomes per robot role", "", *_role_table(s, reference, config.behaviours, sim), ""]
        lines += (_not_judged(s, sim) + _by_human(s, sim) + _pairings(s, reference, sim) + _goals_differ(s, reference, sim)
                  + _tagged(s, reference, sim) + _distributions(s, reference, sim))
        if i == 0 and splits_of is not None and sim is None:  # a partial robot study's split says nothing new
            lines += splits.markdown(splits_of, label)
        lines += _recogniser_lines(s, label, reference.get("intent_accuracy"), passive_test, sim)
        if s["errors"]:
            lines += [f"**{wording.counted(s['errors'], 'trial')} raised errors**; see the rows with an `error` in "
                      "results.jsonl.", ""]
    if assumptions is not None:
        lines += rests_on.markdown(assumptions)
    if plots:
        lines += ["## Plots", ""] + [f"![{Path(p).stem}]({Path(p).name})" for p in plots] + [""]
    if recordings:
        lines += ["The example trials, re-run to draw their figures, are recorded in full (every 500 Hz period, MCAP, "
                  "as `run --record` records a trial; `proactive export` reads them): "
                  + ", ".join(f"[{_relative(p)}]({_relative(p)})" for p in recordings) + ".", ""]
    return "\n".join(lines)


def _relative(path: str) -> str:
    """A file of the study's folder as the report names it: from the folder (`recordings/00-001.mcap`)."""
    return f"{Path(path).parent.name}/{Path(path).name}"


def plain(value):
    """A located YAML tree as plain JSON values (for report.json and worker processes)."""
    return json.loads(json.dumps(value))


def commit_states(config) -> dict[str, set]:
    """Robot role -> the names of its chart's top states that include another chart (a commit: KCG)."""
    from proactive_hri import statecharts

    from ..config import resolve_behaviour

    out = {}
    for role, chart in config.behaviours.items():
        try:
            spec = statecharts.load(resolve_behaviour(str(chart), config.path.parent, config.search),
                                    overrides=config.overrides_for(role), require_bound=False, search=config.search)
        except (LookupError, ValueError):  # a role its config never runs may name nothing loadable
            continue
        out[role] = {name for name, state in spec.states.items() if state.include is not None}
    return out


def ceilings_of(config) -> dict | None:
    """What bounds a pairing's successes (`ceiling`): the roles' success goals, unless the study's hard humans
    restart (`restart:`), whose pause can hand the robot its goal, so nothing bounds them."""
    return None if getattr(config, "restart", False) else getattr(config, "success_goals", None)


def _summaries(config, rows: list[dict]) -> list[tuple[dict, dict]]:
    """(sweep point, summary) of `rows` per grid point of the study."""
    roles = list(config.behaviours)
    commits = commit_states(config) if hasattr(config, "search") else None
    return [(dict(point), summarise_rows([r for r in rows if r["grid"] == g], roles, ceilings_of(config), commits))
            for g, point in enumerate(config.grid())]


def write_report(config, rows: list[dict], out: Path, plots: list[str], digest: str | None = None, *,
                 recordings: list[str] = (), compare: list[dict] | None = None, session: dict | None = None) -> dict:
    """report.json and report.md from `rows`: verified, one per planned trial (the runner's job), or
    per counted trial of a robot study (`session`: {"plant", "planned", "done", "skipped": [{"id",
    "reason"}], "sessions": [{"subject", "start", "host", "hardware"}]}: the head says how much of
    the plan has rows, "partial" if not all, and JSON's `complete`); `recordings`: the example
    trials' recordings, in `out`; `compare`: a simulated study's verified rows of the same plan
    (runtime/study/compare.py), whose figures over exactly the trial ids of `rows` go beside each
    figure, labelled simulated (and in JSON's `compare`)."""
    summaries = _summaries(config, rows)
    assumptions = rests_on.study_assumptions(config)
    splits_of = splits.splits(config, summaries[0][1]) if summaries else []
    report = {"study": config.name, "digest": digest or config.digest, "rows": len(rows),
              "reference": plain(config.reference or {}), "points": [{"sweep": p, "summary": s} for p, s in summaries],
              "rests_on": rests_on.merged(assumptions), "splits": splits_of}
    if recordings:
        report["recordings"] = [_relative(p) for p in recordings]
    if session is not None:
        report["session"] = plain(session)
        report["complete"] = len(rows) >= session["planned"]
    simulated = None
    if compare is not None:
        ids = {r["id"] for r in rows}
        same = [r for r in compare if r["id"] in ids]
        simulated = _summaries(config, same)
        report["compare"] = {"label": SIMULATED, "rows": len(same),
                             "points": [{"sweep": p, "summary": s} for p, s in simulated]}
    write_atomic(out / "report.json", json.dumps(report, indent=2) + "\n")
    write_atomic(out / "report.md", markdown(config, summaries, plots, len(rows), digest, passive_test_accuracy(),
                                             recordings=recordings, compare=simulated, session=session,
                                             assumptions=assumptions, splits_of=splits_of))
    return report
