"""The split of human commitments within a robot role as an input the report shows, not one fixed
assumption: each role's rows over every split of its undetermined trials, and the range of splits
the reference's own counts allow.

A role's `roles:` entries whose `source:` is the paper are fixed; the others (an assumption, or no
source) are the undetermined part, whose count of hard humans `h` runs from 0 to all of them, the
rest split evenly among the entries' other commitments, as the config splits them. The rows over
`h` reweight this study's own success and abort rates per human commitment: no trial is re-run, so
they say what the split decides given the simulated partners, not what people would do.

The range the reference allows: where a pairing's ceiling is 0 (a simulated hard human never gives
up its goal, an assumption of plant/humans, so a hard human heading elsewhere is never a success),
every such trial is a non-success of the reference's too, so h * P(goals differ) <= trials - success;
a declared `hard_humans_at_least` (a count the reference's text implies) bounds it below.
"""

from __future__ import annotations

import math

from proactive_hri.config import provenance

FIXED = "paper"  # an entry sourced so is the reference's own count


def _free_entries(raw_roles, role: str) -> tuple[list[dict], list[dict]]:
    fixed, free = [], []
    for entry in raw_roles or []:
        if entry["robot"] != role or not entry["trials"]:
            continue
        source = provenance.read(entry["source"], entry.value_at("source"))[0] if "source" in entry else None
        (fixed if source is not None and source.cls == FIXED else free).append(entry)
    return fixed, free


def _rates(summary_role: dict, human: str) -> tuple[float, float] | None:
    """This study's (success, abort) rate against humans of one commitment, over the role's trials."""
    groups = [g for g in summary_role["pairings"] if g["human"] == human]
    trials = sum(g["trials"] for g in groups)
    if not trials:
        return None
    return sum(g["success"] for g in groups) / trials, sum(g["abort"] for g in groups) / trials


def role_split(config, summary: dict, role: str) -> dict | None:
    """The split analysis of one robot role (None where its undetermined trials hold no hard human to vary)."""
    fixed, free = _free_entries(config.raw.get("roles"), role)
    s = summary["roles"].get(role)
    humans = [e["human"] for e in free]
    if s is None or "hard" not in humans or len(set(humans)) < 2:
        return None
    total = sum(e["trials"] for e in free)
    others = [h for h in dict.fromkeys(humans) if h != "hard"]
    rates = {h: _rates(s, h) for h in ("hard", *others)}
    if any(r is None for r in rates.values()):
        return None
    fixed_success = sum(g["success"] for g in s["pairings"]) - sum(
        rates[h][0] * sum(e["trials"] for e in free if e["human"] == h) for h in rates)
    fixed_abort = sum(g["abort"] for g in s["pairings"]) - sum(
        rates[h][1] * sum(e["trials"] for e in free if e["human"] == h) for h in rates)

    def row(h: int) -> dict:
        rest = (total - h) / len(others)
        success = fixed_success + h * rates["hard"][0] + sum(rest * rates[o][0] for o in others)
        abort = fixed_abort + h * rates["hard"][1] + sum(rest * rates[o][1] for o in others)
        return {"hard": h, "success": round(success, 1), "abort": round(abort, 1)}

    declared = sum(e["trials"] for e in free if e["human"] == "hard")
    ref = ((config.reference or {}).get("roles") or {}).get(role) or {}
    low, high, arithmetic = 0, total, []
    at_least = ref.get("hard_humans_at_least")
    if at_least:
        low = min(total, int(at_least["count"]))
        arithmetic.append(f"at least {low} hard humans: {provenance.read(at_least['source'], at_least.at('source'))[0]}")
    capped = any(g["human"] == "hard" and g["ceiling"] == 0 for g in s["pairings"])
    p = next((float(e.get("different_goals", config.different_goals)) for e in free if e["human"] == "hard"), 0.0)
    if capped and p > 0 and "trials" in ref and "success" in ref:
        lost = ref["trials"] - ref["success"]
        high = max(low, min(total, math.floor(round(lost / p, 2))))  # 0.6667 stands for 2/3
        arithmetic.append(
            f"at most {high} hard humans: a simulated hard human heading elsewhere is never a success (the ceiling, an "
            f"assumption), so each is one of the reference's {ref['trials']} - {ref['success']} = {lost} non-successes; "
            f"with goals differing {p:g} of the time, h x {p:g} <= {lost}, h <= {lost} / {p:g} = {lost / p:.2f}")
    curve = [row(h) for h in range(total + 1)]
    return {"role": role, "undetermined": total, "humans": list(dict.fromkeys(humans)), "declared_hard": declared,
            "fixed": sum(e["trials"] for e in fixed), "low": low, "high": high, "arithmetic": arithmetic,
            "reference_success": ref.get("success"), "reference_abort": ref.get("abort"),
            "rates": {h: {"success": round(r[0], 4), "abort": round(r[1], 4)} for h, r in rates.items()},
            "curve": curve, "at_low": curve[low], "at_high": curve[high]}


def splits(config, summary: dict) -> list[dict]:
    return [x for x in (role_split(config, summary, role) for role in summary["roles"]) if x is not None]


def markdown(analyses: list[dict], label: str) -> list[str]:
    if not analyses:
        return []
    lines = ["## The split of human commitments: a declared input", "",
             "The config's `roles:` declares how many trials of each robot role go to each human commitment. Where "
             f"the {label} gives the count (a `source: {{paper: ...}}` entry) it is fixed; the rest is undetermined, "
             "and the rows below run over every split of it: `h` hard humans, the rest split evenly among the "
             "entries' other commitments. They reweight this study's own success and abort rates per commitment "
             "(no trial is re-run): what the split decides, given the simulated partners.", ""]
    for a in analyses:
        rates = ", ".join(f"{h} {100 * r['success']:.0f} % success / {100 * r['abort']:.0f} % abort"
                          for h, r in a["rates"].items())
        others = ", ".join(h for h in a["humans"] if h != "hard")
        lines += [f"**{a['role']}**: {a['fixed']} trials fixed, {a['undetermined']} undetermined (hard, {others}); "
                  f"this study ran {a['declared_hard']} hard humans among them. Rates against each commitment here: "
                  f"{rates}.", ""]
        if a["arithmetic"]:
            lines += [f"The {label}'s counts allow {a['low']} to {a['high']} hard humans:", "",
                      *(f"- {line}" for line in a["arithmetic"]), ""]
        else:
            lines += [f"The {label}'s counts bound no split: 0 to {a['undetermined']} hard humans.", ""]
        ref = "" if a["reference_success"] is None else f" ({label}: {a['reference_success']})"
        span = a["curve"][a["low"]:a["high"] + 1]
        success = sorted(r["success"] for r in span)
        abort = sorted(r["abort"] for r in span)
        lines += [f"Over that range, {a['role']} succeeds in {success[0]:.0f} to {success[-1]:.0f} "
                  f"trials{ref} with {abort[0]:.0f} to {abort[-1]:.0f} safety aborts"
                  + ("" if a["reference_abort"] is None else f" ({label}: {a['reference_abort']})")
                  + ". Every split:", "",
                  "| hard humans | " + " | ".join(str(r["hard"]) for r in a["curve"][::_step(a)]) + " |",
                  "|---" * (len(a["curve"][::_step(a)]) + 1) + "|",
                  "| success | " + " | ".join(f"{r['success']:.0f}" for r in a["curve"][::_step(a)]) + " |",
                  "| safety abort | " + " | ".join(f"{r['abort']:.0f}" for r in a["curve"][::_step(a)]) + " |", ""]
    return lines + ["The figure `splits.png` (under Plots) draws the same rows.", ""]


def _step(a: dict) -> int:
    return max(1, math.ceil(len(a["curve"]) / 12))
