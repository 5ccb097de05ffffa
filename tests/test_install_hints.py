"""An install hint (a message's, the README's) names the distribution as it is on the package index
(proactive-hri) and an extra it declares."""

import re
import sys
from importlib.metadata import metadata
from pathlib import Path

import pytest

from proactive_hri.plant.ur.config import HardwareError
from proactive_hri.plant.ur.plant import import_ur_rtde

ROOT = Path(__file__).resolve().parents[1]
HINT = re.compile(r"pip install (?:-e )?'([^'\[]+)\[([\w,-]+)\]'")


def test_every_install_hint_of_the_package_names_the_distribution_and_one_of_its_extras():
    meta = metadata("proactive-hri")
    extras = set(meta.get_all("Provides-Extra"))
    files = [ROOT / "README.md", *(path for folder in ("runtime", "plant", "statecharts", "proactive_hri")
                                   for path in (ROOT / folder).rglob("*.py"))]
    hints = [(path, m.groups()) for path in files for m in HINT.finditer(path.read_text())]
    assert len(hints) >= 5  # ur_rtde's, dask's and pyarrow's in the messages, and the README's
    for path, (dist, wanted) in hints:
        assert dist in ("proactive-hri", "."), f"{path}: pip install '{dist}[...]' names no distribution of ours"
        assert set(wanted.split(",")) <= extras, f"{path}: extra {wanted} is not one of {sorted(extras)}"


def test_without_ur_rtde_the_robot_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "rtde_control", None)  # an import of it now fails as if it were missing
    with pytest.raises(HardwareError, match=re.escape("pip install 'proactive-hri[hardware]'")):
        import_ur_rtde()
