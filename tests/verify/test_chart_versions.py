"""The chart a properties file checks is loaded again when a file it came from changes."""

from __future__ import annotations

import shutil

from proactive_hri.runtime.paths import behaviours_dir
from proactive_hri.runtime.verify.scenario import chart_spec


def test_a_chart_follows_an_edit_of_the_library_it_uses(tmp_path):
    for name in ("kcg.yaml", "common.yaml"):
        shutil.copy(behaviours_dir() / name, tmp_path / name)
    chart = str(tmp_path / "kcg.yaml")
    first = chart_spec(chart)
    assert chart_spec(chart) is first  # kept while its files are as they were
    common = tmp_path / "common.yaml"
    text = common.read_text()
    assert "value: 0.2             # s, F_act" in text
    # (one character longer: a file's clock may not tick between two writes this close, its size does)
    common.write_text(text.replace("value: 0.2             # s, F_act", "value: 0.35             # s, F_act"))
    again = chart_spec(chart)
    assert first.parameters["T_transient"] == 0.2 and again.parameters["T_transient"] == 0.35
