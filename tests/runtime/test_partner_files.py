"""A population's new subjects: drawn as its own subjects are, and afresh when its file changes."""

from __future__ import annotations

import re

from proactive_hri.plant.humans.params import DECLARED
from proactive_hri.runtime.partner_files import load_population, new_subject
from proactive_hri.runtime.paths import specs_dir
from proactive_hri.config.source import Where


def _population(tmp_path, seed: int):
    text = (specs_dir() / "humans" / "population.yaml").read_text()
    path = tmp_path / "pop.yaml"
    path.write_text(re.sub(r"(?m)^seed: \d+", f"seed: {seed}", text))
    return path


def test_a_new_subject_is_the_populations_draw_past_its_own_subjects(tmp_path):
    _population(tmp_path, 3)
    pop = load_population("pop.yaml", tmp_path, Where("t.yaml", 1, 1))
    drawn = new_subject("pop.yaml", tmp_path, 7)
    assert drawn == {name: pop.draw(name, pop.size + 7) for name in DECLARED}
    assert new_subject("pop.yaml", tmp_path, 7) == drawn


def test_a_new_subject_follows_an_edit_of_its_population_file(tmp_path):
    _population(tmp_path, 3)
    before = new_subject("pop.yaml", tmp_path, 7)
    _population(tmp_path, 123456)  # (another size too: the file's identity changes however coarse its clock)
    after = new_subject("pop.yaml", tmp_path, 7)
    pop = load_population("pop.yaml", tmp_path, Where("t.yaml", 1, 1))
    assert pop.seed == 123456 and after == {name: pop.draw(name, pop.size + 7) for name in DECLARED}
    assert after != before
