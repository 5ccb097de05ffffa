"""The installed proactive: its version, a complete package list, and shipped data nothing on sys.path can shadow."""

import importlib.metadata
import os
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

from proactive_hri.runtime.version import DISTRIBUTION

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
CODE = ("statecharts", "runtime", "plant")
DATA = {"behaviours": "runtime.shipped.behaviours", "specs": "runtime.shipped.specs"}

# What a child prints: where `runtime` came from and where the shipped data is, and that the
# shipped `soft` chart and population are the ones a trial gets.
PROBE = """
import runtime.paths, runtime.config, runtime.partner_files
print(runtime.paths.__file__)
print(runtime.paths.behaviours_dir())
print(runtime.paths.specs_dir())
print(runtime.config.resolve_behaviour("soft", runtime.paths.specs_dir() / "trials"))
print(runtime.partner_files.population_path("population", runtime.paths.specs_dir()))
"""


def decoys(folder: Path) -> Path:
    """A working folder with the user's own `behaviours/`, `specs/` and `runtime/` in it."""
    for name in ("behaviours", "specs", "specs/humans", "specs/trials", "runtime"):
        (folder / name).mkdir(parents=True)
    (folder / "behaviours" / "__init__.py").write_text("")  # even as regular packages they are never asked
    (folder / "specs" / "__init__.py").write_text("")
    (folder / "behaviours" / "soft.yaml").write_text("statechart: soft\nparameters: {mine: 1}\n")
    (folder / "specs" / "humans" / "population.yaml").write_text("population: mine\n")
    (folder / "runtime" / "notes.txt").write_text("a folder of the user's, not a package\n")
    return folder


def run(args, cwd, env=None):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, cwd=cwd, timeout=300,
                          env={**os.environ, **(env or {})})


def test_version_comes_from_the_installed_distribution():
    out = run(["-m", "proactive_hri", "--version"], ROOT)
    assert out.returncode == 0 and out.stdout == f"proactive {importlib.metadata.version(DISTRIBUTION)}\n"


def test_the_package_list_names_every_folder_the_wheel_needs():
    listed = set(PYPROJECT["tool"]["setuptools"]["packages"])
    assert PYPROJECT["tool"]["setuptools"]["package-dir"] == {package: top for top, package in DATA.items()}
    wanted = set()
    for top in CODE:
        for folder in [ROOT / top, *(ROOT / top).rglob("*")]:
            if folder.is_dir() and folder.name != "__pycache__" and any(
                    p.suffix in (".py", ".json", ".yaml") for p in folder.iterdir()):
                wanted.add(".".join(folder.relative_to(ROOT).parts))
    for top, package in DATA.items():
        for folder in [ROOT / top, *(ROOT / top).rglob("*")]:
            if folder.is_dir() and folder.name != "__pycache__":
                wanted.add(".".join((package, *folder.relative_to(ROOT / top).parts)))
    assert listed == wanted


def test_a_users_folders_in_the_current_directory_do_not_shadow_the_checkout(tmp_path):
    cwd = decoys(tmp_path)
    out = run(["-c", PROBE], cwd)  # `-c` and `-m` put the current directory first on sys.path
    assert out.returncode == 0, out.stderr
    paths = out.stdout.split()
    assert paths == [str(ROOT / "runtime" / "paths.py"), str(ROOT / "behaviours"), str(ROOT / "specs"),
                     str(ROOT / "behaviours" / "soft.yaml"), str(ROOT / "specs" / "humans" / "population.yaml")]
    trial = run(["-m", "proactive_hri", "run", str(ROOT / "specs" / "trials" / "soft_vs_none.yaml")], cwd)
    assert trial.returncode == 0 and trial.stdout.startswith("soft_vs_none: "), trial.stderr


@pytest.mark.slow
def test_a_wheel_ships_its_data_beneath_runtime_and_nothing_shadows_it(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / name, src / name)
    for top in (*CODE, *DATA):
        shutil.copytree(ROOT / top, src / top, ignore=shutil.ignore_patterns("__pycache__"))
    built = run(["-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "-w", str(tmp_path / "dist"),
                 str(src)], tmp_path)
    assert built.returncode == 0, built.stderr
    (wheel,) = (tmp_path / "dist").glob("*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert {n.split("/")[0] for n in names} == {*CODE, f"{DISTRIBUTION.replace('-', '_')}-0.1.0.dist-info"}
    assert "runtime/shipped/behaviours/common.yaml" in names and any(n.endswith("/licenses/LICENSE") for n in names)
    site = tmp_path / "site"
    installed = run(["-m", "pip", "install", "-q", "--no-deps", "--no-index", "--target", str(site), str(wheel)],
                    tmp_path)
    assert installed.returncode == 0, installed.stderr

    # The installed copy first on sys.path, as site-packages is for a normal install; the current
    # directory (with its decoys, `runtime/` among them) before it.
    cwd = decoys(tmp_path / "work")
    env = {"PYTHONPATH": str(site)}
    out = run(["-c", PROBE], cwd, env)
    assert out.returncode == 0, out.stderr
    shipped = site / "runtime" / "shipped"
    assert out.stdout.split() == [str(site / "runtime" / "paths.py"), str(shipped / "behaviours"),
                                  str(shipped / "specs"), str(shipped / "behaviours" / "soft.yaml"),
                                  str(shipped / "specs" / "humans" / "population.yaml")]
    trial = run(["-m", "proactive_hri", "run", str(shipped / "specs" / "trials" / "soft_vs_none.yaml")], cwd, env)
    assert trial.returncode == 0 and trial.stdout.startswith("soft_vs_none: "), trial.stderr
