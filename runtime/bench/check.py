"""What `proactive check` costs, the bound that the hostile-input tests rely on without timing it.

Seconds of the first check in the process (nothing cached) of: the generated worst-case charts,
every shipped chart, the slowest shipped config of each kind, and the largest hostile inputs the
reader refuses (an alias bomb, 5,000-deep nesting).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from proactive_hri.statecharts.bench_check import check_figures

from ..check import check_file  # the very check a user runs
from ..control.vocabulary import ROBOT_VOCABULARY
from ..paths import behaviours_dir, specs_dir

HOSTILE = {
    "alias bomb, 1 KB": "x0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
        f"x{i}: &a{i} [{', '.join(f'*a{i - 1}' for _ in range(10))}]\n" for i in range(1, 9)),
    "nesting 5000 deep": "x: " + "[" * 5000 + "]" * 5000 + "\n",
}


def _timed(path: Path) -> float:
    t0 = time.perf_counter()
    check_file(path)
    return time.perf_counter() - t0


def check_bench() -> dict:
    figures = {f"chart {k} s": v for k, v in
               check_figures(ROBOT_VOCABULARY, sorted(p for p in behaviours_dir().glob("*.yaml")
                                                     if not p.name.endswith(".props.yaml"))).items()}
    for kind, folder in (("trial", "trials"), ("study", "studies"), ("population", "humans"), ("hardware", "hardware")):
        slowest = max(((_timed(p), p.name) for p in sorted((specs_dir() / folder).glob("*.yaml"))), default=(0.0, "-"))
        figures[f"{kind} config, slowest ({slowest[1]}) s"] = slowest[0]
    with tempfile.TemporaryDirectory() as tmp:
        for label, text in HOSTILE.items():
            path = Path(tmp) / "hostile.yaml"
            path.write_text(text)
            figures[f"hostile: {label} s"] = _timed(path)
    return {k: round(v, 4) for k, v in figures.items()}
