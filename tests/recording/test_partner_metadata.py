"""A recording names a simulated partner's population as the trial config named it: a name a
replay can load again, the same in every recording of the trial (not a loaded object's text)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from mcap.reader import make_reader

ROOT = Path(__file__).resolve().parents[2]


def partner_of(path: Path) -> str:
    with open(path, "rb") as f:
        return next(m.metadata["partner"] for m in make_reader(f).iter_metadata() if m.name == "config")


def test_the_partner_s_population_is_recorded_by_its_name(tmp_path):
    for name in ("a.mcap", "b.mcap"):
        run = subprocess.run([sys.executable, "-m", "proactive_hri", "run", str(ROOT / "specs/trials/soft_vs_none.yaml"),
                              "--record", name], cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, run.stderr
    partner = json.loads(partner_of(tmp_path / "a.mcap"))
    assert partner["population"] == "population" and partner["kind"] == "human"
    assert partner_of(tmp_path / "a.mcap") == partner_of(tmp_path / "b.mcap")
