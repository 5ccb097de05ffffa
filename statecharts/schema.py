"""The JSON Schema of the spec language, generated from the key tables of `language.py`.

`statecharts/schema.json` is this output, shipped in the package so that editors check and
complete specs: put `# yaml-language-server: $schema=<path or URL of schema.json>` on the first
line of a behaviour file (the YAML extension of VS Code and other yaml-language-server clients
read it). A test keeps the shipped file equal to `schema()`.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..config import provenance
from .language import (CHART_KEYS, COMMITMENTS, CONSTRAINT_KEYS, OUTCOME_CLASSES, OUTCOME_GOALS, OUTCOME_KEYS,
                       PARAMETER_KEYS, STATE_KEYS, TRANSITION_KEYS)

SCHEMA_PATH = Path(__file__).with_name("schema.json")
NAME = "^[A-Za-z][A-Za-z0-9_]*$"
PATH = "^[A-Za-z][A-Za-z0-9_]*(\\.[A-Za-z][A-Za-z0-9_]*)*$"


def _one_or_list(item: dict) -> dict:
    return {"oneOf": [item, {"type": "array", "minItems": 1, "items": item}]}


def _described(keys: dict, types: dict) -> dict:
    return {key: {**types[key], "description": text} for key, text in keys.items()}


def schema() -> dict:
    expression = {"description": "An expression: numbers, names, and/or/not, comparisons, + - * /, calls of "
                                 "declared functions.", "type": ["string", "number", "boolean"]}
    actions = {"description": "An action call `name(arg, ...)`, or a list of them.",
               "oneOf": [{"type": "string"}, {"type": "array", "items": {"type": "string"}}]}
    text = {"type": "string"}
    chart_types = {
        "statechart": {"type": "string", "pattern": NAME},
        "doc": text,
        "uses": {"oneOf": [{"type": "string"}, {"type": "array", "items": {"type": "string"}}]},
        "parameters": {"type": "object", "additionalProperties": {"$ref": "#/definitions/parameter"}},
        "initial": {"type": "string", "pattern": NAME},
        "states": {"$ref": "#/definitions/states"},
        "outcomes": {"type": "array", "minItems": 1, "items": {"$ref": "#/definitions/outcome"}},
        "tags": {"type": "object", "minProperties": 1, "propertyNames": {"pattern": NAME},
                 "additionalProperties": _one_or_list({"type": "string", "pattern": PATH})},
        "constraints": {"type": "array", "minItems": 1, "items": {"$ref": "#/definitions/constraint"}},
    }
    outcome_types = {
        "final": _one_or_list({"type": "string", "pattern": PATH}),
        "goal": _one_or_list({"enum": list(OUTCOME_GOALS)}),
        "human": _one_or_list({"enum": list(COMMITMENTS)}),
        "class": {"enum": list(OUTCOME_CLASSES)},
        "reason": {"type": "string", "pattern": "^[^\\n]+$"},
    }
    constraint_types = {"check": {"$ref": "#/definitions/expression"}, "doc": text}
    state_types = {
        "doc": text,
        "initial": {"type": "string", "pattern": NAME},
        "states": {"$ref": "#/definitions/states"},
        "transitions": {"type": "array", "items": {"$ref": "#/definitions/transition"}},
        "enter": {"$ref": "#/definitions/actions"},
        "during": {"$ref": "#/definitions/actions"},
        "exit": {"$ref": "#/definitions/actions"},
        "final": {"type": "boolean"},
        "include": {"type": "string"},
        "with": {"type": "object", "additionalProperties": {"$ref": "#/definitions/expression"}},
        "source": {"$ref": "#/definitions/source"},
    }
    transition_types = {
        "to": {"type": "string"},
        "when": {"$ref": "#/definitions/expression"},
        "after": {"$ref": "#/definitions/expression"},
        "doc": text,
        "source": {"$ref": "#/definitions/source"},
    }
    parameter_types = {"value": {"$ref": "#/definitions/value"}, "source": {"$ref": "#/definitions/source"}}
    return {
        "$schema": "http://json-schema.org/draft-07/schema#",
        "$id": "https://github.com/proactive/statecharts/schema.json",
        "title": "proactive statechart",
        "description": "A behaviour statechart (or a parameter library) of the proactive spec language.",
        "type": "object",
        "required": ["statechart"],
        "additionalProperties": False,
        "properties": _described(CHART_KEYS, chart_types),
        "definitions": {
            "states": {"type": "object", "minProperties": 1,
                       "propertyNames": {"pattern": NAME},
                       "additionalProperties": {"oneOf": [{"$ref": "#/definitions/state"}, {"type": "null"}]}},
            "state": {"type": "object", "additionalProperties": False,
                      "properties": _described(STATE_KEYS, state_types)},
            "transition": {"type": "object", "additionalProperties": False, "required": ["to"],
                           "properties": _described(TRANSITION_KEYS, transition_types)},
            "outcome": {"type": "object", "additionalProperties": False, "required": ["class", "reason"],
                        "properties": _described(OUTCOME_KEYS, outcome_types)},
            "constraint": {"oneOf": [{"$ref": "#/definitions/expression"},
                                     {"type": "object", "additionalProperties": False, "required": ["check"],
                                      "properties": _described(CONSTRAINT_KEYS, constraint_types)}]},
            "actions": actions,
            "expression": expression,
            "parameter": {
                "description": "A value, or a declaration {value: ..., source: ...} that says where it comes from.",
                "oneOf": [{"$ref": "#/definitions/value"},
                          {"type": "object", "additionalProperties": False, "required": ["value"],
                           "properties": _described(PARAMETER_KEYS, parameter_types)}],
            },
            "value": {
                "description": "A number, boolean, goal (g1, g2, ..., none), table of numbers ({weak: 0.8, ...}), "
                               "list of names, or null (required: bound by an override or `with`).",
                "oneOf": [{"type": "number"}, {"type": "boolean"}, {"type": "null"},
                          {"type": "string", "pattern": "^(g[1-9][0-9]{0,2}|none)$"},
                          {"type": "object", "additionalProperties": {"type": "number"},
                           "propertyNames": {"not": {"enum": sorted(PARAMETER_KEYS)}}},
                          {"type": "array", "items": {"type": ["string", "number"]}}],
            },
            "source": provenance.schema(),
        },
    }


def schema_text() -> str:
    return json.dumps(schema(), indent=2) + "\n"
