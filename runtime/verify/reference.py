"""What a property may read, as data and as text (`proactive vocabulary --properties [CHART]`).

Generated from the declarations in `signals.py` (and, for a chart, from its loaded parameters and
states), so it cannot drift from what `load_properties` compiles against.
"""

from __future__ import annotations

from proactive_hri.plant.humans.params import DECLARED
from proactive_hri.statecharts.reference import reference

from ..property_schema import FORMS
from .signals import (FUNCTIONS, OTHER_OUTCOMES, PARTNER_EVENTS, PARTNER_KINDS, ROW_SIGNALS, SCENARIO_FUNCTIONS,
                      SCENARIO_NAMES, TRIAL_SIGNALS, chart_shape, vocabulary_for)

FORM_DOCS = {
    "always": "always: E -- E on every recorded period",
    "never": "never: E -- E on no period",
    "eventually": "eventually: E, within: T -- E on some period at most T s after the grasp (no within: before the end)",
    "whenever": "whenever: A, then: B, within: T -- every period with A is followed within T s (0: the same period) by one with B",
    "at_end": "at_end: E -- E on the last period",
}
assert set(FORM_DOCS) == set(FORMS)
WHERE = "where: E limits a property to the trials it is about; E may read only the scenario (marked `scenario`)"


def _entry(d, scenario: bool) -> dict:
    return {"name": d.name, "type": d.type, "unit": d.unit, "doc": d.doc, "scenario": scenario}


def properties_reference(chart=None) -> dict:
    """Every signal and function a property may use; with a chart (a loaded `Spec`), its parameters and states too."""
    functions = reference(vocabulary_for({}))["functions"]
    for f in functions:
        f["scenario"] = f["name"] in SCENARIO_FUNCTIONS
    out = {
        "per_period": [_entry(d, False) for d in ROW_SIGNALS],
        "per_trial": [_entry(d, d.name in SCENARIO_NAMES) for d in TRIAL_SIGNALS],
        "subject": [{"name": f"human_{n}", "type": "number", "unit": d.unit, "doc": d.doc, "scenario": True}
                    for n, d in DECLARED.items()],
        "chart_parameters": "every number or boolean parameter of the chart by its name (F_abort), a table's "
                            "entries flattened (v_max: {x: ...} -> v_max_x); the scenario's values",
        "functions": functions,
        "quoted_names": {"in_state, was_in, entered": "a state of the chart, by its dotted path",
                         "happened": list(PARTNER_EVENTS), "partner_is": list(PARTNER_KINDS),
                         "outcome_is": ["a final state's name", *OTHER_OUTCOMES]},
        "forms": [FORM_DOCS[f] for f in FORMS] + [WHERE],
        "language": reference(vocabulary_for({}))["language"],
        "types": reference(vocabulary_for({}))["types"],
    }
    if chart is not None:
        taken = {d.name for d in (*ROW_SIGNALS, *TRIAL_SIGNALS)}
        vocab = vocabulary_for(chart.parameters)
        out["chart"] = chart.name
        out["chart_parameters"] = [{"name": n, "type": d.type, "unit": d.unit, "doc": _param_doc(chart, n),
                                    "scenario": True}
                                   for n, d in vocab.inputs.items() if d.doc == "chart parameter" and n not in taken]
        out["states"] = sorted(chart_shape(chart).states)
    return out


def _param_doc(chart, name: str) -> str:
    """A parameter's trailing YAML comment (its unit and source) and the chart that declares it."""
    param = chart.params.get(name) or chart.params.get(name.rsplit("_", 1)[0])  # v_max_x: the table v_max
    if param is None:
        return "chart parameter"
    return f"{param.origin}.{param.name}" + (f": {param.comment}" if param.comment else "")


def _line(d: dict) -> str:
    kind = d["type"] + (f" [{d['unit']}]" if d["unit"] else "")
    return f"  {d['name']:<26}  {kind:<14}  {d['doc']}" + ("  (scenario)" if d["scenario"] else "")


def properties_reference_text(ref: dict) -> str:
    """The reference as aligned text: one signal a line, its type, unit and doc beside it."""
    lines = ["signals per recorded period (500 Hz)"] + [_line(d) for d in ref["per_period"]]
    lines += ["", "signals per trial (the same on every period)"] + [_line(d) for d in ref["per_trial"]]
    lines += ["", "the subject's parameters (0 when the partner is no human)"] + [_line(d) for d in ref["subject"]]
    lines += ["", "the chart's parameters" + (f" ({ref['chart']})" if "chart" in ref else "")]
    if isinstance(ref["chart_parameters"], str):
        lines.append(f"  {ref['chart_parameters']} (name a chart to list them: --properties CHART)")
    else:
        lines += [_line(d) for d in ref["chart_parameters"]]
    lines += ["", "functions"]
    for f in ref["functions"]:
        args = ", ".join(f"{a['name']}: {a['type']}" for a in f["args"])
        lines += [f"  {f['name']}({args}) -> {f['returns']}" + ("  (scenario)" if f["scenario"] else ""),
                  f"      {f['doc']}"]
    lines += ["", "quoted names (the argument of a function that takes text)"]
    for what, names in ref["quoted_names"].items():
        lines.append(f"  {what:<26}  {names if isinstance(names, str) else ', '.join(names)}")
    if "states" in ref:
        lines.append(f"  {'states of ' + ref['chart']:<26}  {', '.join(ref['states'])}")
    lines += ["", "forms"] + [f"  {f}" for f in ref["forms"]]
    lang = ref["language"]
    lines += ["", "expression language", f"  {'goals':<17}  {lang['goals']}",
              f"  {'literals':<17}  {', '.join(f'{k} ({v})' for k, v in lang['literals'].items())}",
              f"  {'numbers':<17}  {lang['numbers']}"]
    lines += [f"  {ops:<17}  {doc}" for ops, doc in lang["operators"].items()]
    lines += [f"  {d['name']}({', '.join(a['name'] for a in d['args'])})  {d['doc']}" for d in lang["functions"]]
    lines += ["", "types"] + [f"  {name:<8} {doc}" for name, doc in ref["types"].items()]
    return "\n".join(lines) + "\n"
