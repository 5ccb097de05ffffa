"""Counts in messages agree with their nouns: "1 example", "2 examples", never "1 examples"."""

import subprocess
import sys

import pytest
from hypothesis import given
from hypothesis import strategies as st

from proactive_hri.config.wording import IRREGULAR, among, counted, plural


@given(st.integers(min_value=0, max_value=10**6), st.sampled_from(["example", "trial", "subject", "row", "property"]))
def test_one_takes_the_singular_every_other_count_the_plural(n, noun):
    said = counted(n, noun)
    assert said.startswith(f"{n} ")
    if n == 1:
        assert said == f"1 {noun}"
    else:
        assert said == f"{n} {IRREGULAR.get(noun, noun + 's')}" and said.endswith("s")
    assert plural(n, noun) == said.split(" ", 1)[1]


@given(st.integers(min_value=0, max_value=10**6), st.integers(min_value=0, max_value=10**6))
def test_a_part_agrees_with_the_whole_and_its_verb_with_the_part(n, m):
    said = among(n, m, "trial")
    assert said == f"{n} of {m} {'trial' if m == 1 else 'trials'} {'is' if n == 1 else 'are'}"


def test_an_irregular_noun():
    assert (counted(1, "property"), counted(6, "property"), counted(0, "entry")) == \
        ("1 property", "6 properties", "0 entries")


ONE_PROPERTY = """behaviour: kcg
given:
  robot_goal: [g1, g2, g3]
  partner: {kind: none}
  duration: 4
properties:
  action_force_within_F_max:
    always: F_act <= F_max + 1e-9
"""


def test_verify_with_one_example_of_one_property_says_so(tmp_path):
    (tmp_path / "one.props.yaml").write_text(ONE_PROPERTY)
    out = subprocess.run([sys.executable, "-m", "proactive_hri", "verify", "kcg", "--properties", "one.props.yaml",
                          "--examples", "1", "--no-plot", "--database", "", "--out", str(tmp_path / "out")],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "passed  action_force_within_F_max (1 example)" in out.stdout, out.stdout
    assert "1 of 1 property held" in out.stdout, out.stdout
    assert "1 examples" not in out.stdout + out.stderr and "1 trials" not in out.stdout + out.stderr


def test_a_study_whose_roles_add_up_to_one_trial_says_one_trial(tmp_path):
    from proactive_hri.config.source import SourceError
    from proactive_hri.runtime.study.config import load_study_config

    path = tmp_path / "s.yaml"
    path.write_text("study: s\npopulation: population\ntrials_per_subject: 3\nseed: 1\n"
                    "roles:\n  - {robot: soft, human: none, trials: 1}\n")
    with pytest.raises(SourceError, match="the roles add up to 1 trial, not a multiple of trials_per_subject = 3"):
        load_study_config(path)


def test_a_study_of_one_subject_and_one_trial_says_so():
    import dataclasses
    from pathlib import Path

    from proactive_hri.runtime.study.config import load_study_config
    from proactive_hri.runtime.study.report import markdown, summarise_rows

    config = load_study_config(Path(__file__).parent / "study" / "small.yaml")
    one = dataclasses.replace(config, subjects=1, trials_per_subject=1)
    row = {**one.tasks()[0].to_dict(), "error": "RuntimeError: boom"}  # the one trial, raised
    summary = summarise_rows([row], list(one.behaviours))
    text = markdown(one, [({}, summary)], [], rows=1)
    assert "1 subject × 1 trial." in text and "Built from 1 verified row of" in text, text
    assert "**1 trial raised errors**" in text
