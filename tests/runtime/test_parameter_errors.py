"""A runtime part's refusal of a parameter names the parameter as a field (ParameterError.parameters),
and the trial blames the line that set it: the user's override, never another parameter's line in
the shipped chart (the message's words are no guide: "filter order", "need 0 <= F_min")."""

from __future__ import annotations

from pathlib import Path

import pytest

from proactive_hri.runtime.check import check_file
from proactive_hri.runtime.control.action_force import ActionForce
from proactive_hri.runtime.control.errors import ParameterError
from proactive_hri.runtime.control.filters import design_lowpass
from proactive_hri.runtime.control.loop import Rates
from proactive_hri.config.errors import InputError


@pytest.mark.parametrize("make, parameters", [
    (lambda: design_lowpass(5.0, 200.0, 0), ("filter_order",)),
    (lambda: Rates(500.0, 250.0, 7.0), ("control_rate", "hlc_rate")),
    (lambda: ActionForce(0.2, 20.0, 12.0, 0.002), ("F_min", "F_max")),
])
def test_the_parameters_at_fault_are_a_field_of_the_error(make, parameters):
    with pytest.raises(ParameterError) as info:
        make()
    assert info.value.parameters == parameters
    assert isinstance(info.value, ValueError) and isinstance(info.value, InputError)


@pytest.mark.parametrize("override, name", [
    ("filter_order: 0", "filter_order"), ("filter_order: 2.5", "filter_order"),  # 2.5 was made a 2 without a word
    ("hlc_rate: 7", "hlc_rate"), ("F_min: 20", "F_min"), ("F_max: 0.5", "F_max"),
])
def test_a_refused_override_is_blamed_on_its_own_line(tmp_path: Path, override, name):
    path = tmp_path / "trial.yaml"
    path.write_text(f"behaviour: kcg\nrobot_goal: g2\npartner: {{kind: none}}\noverrides:\n  {override}\n")
    errors = check_file(path)[1]
    assert len(errors) == 1 and errors[0].startswith(f"{path}:5:3: parameter {name}: "), errors
