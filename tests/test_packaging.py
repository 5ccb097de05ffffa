"""The installed proactive: its version, a complete package list, and shipped data nothing on sys.path can shadow."""

import importlib.metadata
import os
import re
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
PACKAGE = "proactive_hri"  # the one import package; its parts are the repository's top-level folders
CODE = ("statecharts", "runtime", "plant")
DATA = ("behaviours", "specs")

# What a child prints: where the runtime came from and where the shipped data is, and that the
# shipped `soft` chart and population are the ones a trial gets.
PROBE = """
from proactive_hri.runtime import config, partner_files, paths
print(paths.__file__)
print(paths.behaviours_dir())
print(paths.specs_dir())
print(config.resolve_behaviour("soft", paths.specs_dir() / "trials"))
print(partner_files.population_path("population", paths.specs_dir()))
"""


def decoys(folder: Path) -> Path:
    """A working folder with the user's own packages named like every part of proactive."""
    for name in ("behaviours", "specs", "specs/humans", "specs/trials", *CODE):
        (folder / name).mkdir(parents=True)
    for name in (*DATA, *CODE):  # regular packages, the strongest claim on an import
        (folder / name / "__init__.py").write_text("raise SystemExit('a decoy was imported')\n")
    (folder / "behaviours" / "soft.yaml").write_text("statechart: soft\nparameters: {mine: 1}\n")
    (folder / "specs" / "humans" / "population.yaml").write_text("population: mine\n")
    return folder


def run(args, cwd, env=None):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, cwd=cwd, timeout=300,
                          env={**os.environ, **(env or {})})


def test_version_comes_from_the_installed_distribution():
    out = run(["-m", "proactive_hri", "--version"], ROOT)
    assert out.returncode == 0 and out.stdout == f"proactive {importlib.metadata.version(DISTRIBUTION)}\n"


def test_the_package_list_names_every_folder_the_wheel_needs():
    listed = set(PYPROJECT["tool"]["setuptools"]["packages"])
    assert PYPROJECT["tool"]["setuptools"]["package-dir"] == {f"{PACKAGE}.{top}": top for top in (*CODE, *DATA)}
    wanted = {PACKAGE, *(".".join(folder.relative_to(ROOT).parts) for folder in (ROOT / PACKAGE).rglob("*")
                         if folder.is_dir() and any(p.suffix == ".py" for p in folder.iterdir()))}
    for top in (*CODE, *DATA):
        for folder in [ROOT / top, *(ROOT / top).rglob("*")]:
            if folder.is_dir() and folder.name != "__pycache__" and (top in DATA or any(
                    p.suffix in (".py", ".json", ".yaml") for p in folder.iterdir())):
                wanted.add(".".join((PACKAGE, *folder.relative_to(ROOT).parts)))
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


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """The wheel built offline from the checkout and installed into a folder: (wheel file, that folder).
    Built once for every test of the installed package."""
    tmp_path = tmp_path_factory.mktemp("wheel")
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / name, src / name)
    for top in (PACKAGE, *CODE, *DATA):
        shutil.copytree(ROOT / top, src / top, ignore=shutil.ignore_patterns("__pycache__"))
    built = run(["-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "-w", str(tmp_path / "dist"),
                 str(src)], tmp_path)
    assert built.returncode == 0, built.stderr
    (wheel,) = (tmp_path / "dist").glob("*.whl")
    site = tmp_path / "site"
    installed = run(["-m", "pip", "install", "-q", "--no-deps", "--no-index", "--target", str(site), str(wheel)],
                    tmp_path)
    assert installed.returncode == 0, installed.stderr
    return wheel, site


@pytest.mark.slow
def test_a_wheel_installs_one_package_that_nothing_shadows(wheel, tmp_path):
    wheel, site = wheel
    names = zipfile.ZipFile(wheel).namelist()
    assert {n.split("/")[0] for n in names} == {PACKAGE, f"{DISTRIBUTION.replace('-', '_')}-0.1.0.dist-info"}
    assert f"{PACKAGE}/behaviours/common.yaml" in names and any(n.endswith("/licenses/LICENSE") for n in names)

    # The installed copy first on sys.path, as site-packages is for a normal install; the current
    # directory (with its decoys, `runtime/` among them) before it.
    cwd = decoys(tmp_path / "work")
    env = {"PYTHONPATH": str(site)}
    out = run(["-c", PROBE], cwd, env)
    assert out.returncode == 0, out.stderr
    shipped = site / PACKAGE
    assert out.stdout.split() == [str(shipped / "runtime" / "paths.py"), str(shipped / "behaviours"),
                                  str(shipped / "specs"), str(shipped / "behaviours" / "soft.yaml"),
                                  str(shipped / "specs" / "humans" / "population.yaml")]
    trial = run(["-m", "proactive_hri", "run", str(shipped / "specs" / "trials" / "soft_vs_none.yaml")], cwd, env)
    assert trial.returncode == 0 and trial.stdout.startswith("soft_vs_none: "), trial.stderr


@pytest.mark.slow
def test_the_wheel_requires_hypothesis_for_every_install(wheel):
    """`proactive verify` and a properties file's check need hypothesis: a plain dependency, not an extra."""
    wheel, _ = wheel
    with zipfile.ZipFile(wheel) as z:
        meta = z.read(next(n for n in z.namelist() if n.endswith(".dist-info/METADATA"))).decode()
    requires = [line.split(":", 1)[1].strip() for line in meta.splitlines() if line.startswith("Requires-Dist:")]
    hypothesis = [r for r in requires if r.split(">")[0].split("=")[0].split(";")[0].strip() == "hypothesis"]
    assert any("extra ==" not in r for r in hypothesis), requires


def _matrix():
    """The chart-resolution matrix of tests/e2e (its user folder, commands and expectations)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("chart_resolution_matrix",
                                                  ROOT / "tests" / "e2e" / "test_chart_resolution.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


MATRIX = _matrix()


@pytest.fixture(scope="module")
def installed_user(wheel, tmp_path_factory):
    _, site = wheel
    root = tmp_path_factory.mktemp("user")
    places = MATRIX.user_folder(root, site / PACKAGE / "behaviours")
    return site, root, {p: (*places[p], MATRIX.configs(root, p, places[p][1])) for p in places}


@pytest.mark.slow
@pytest.mark.parametrize("place", MATRIX.PLACES)
@pytest.mark.parametrize("name", MATRIX.COMMANDS)
def test_every_command_finds_the_chart_from_the_installed_wheel(installed_user, name, place):
    site, root, places = installed_user
    chart, behaviour, env, files = places[place]
    out = MATRIX.proactive(MATRIX.command(name, chart, behaviour, files, root), root, env, pythonpath=str(site))
    assert out.returncode == 0, f"{name} {place}: {out.stderr}"
    assert "Traceback" not in out.stderr
    MATRIX.expect(name, out, chart, files, root)


def readme_plugin_example() -> dict:
    """The README's pytest example: file name -> text."""
    readme = (ROOT / "README.md").read_text()
    section = re.search(r"^### Property tests of your own, with pytest\n(.*?)^## ", readme, flags=re.S | re.M).group(1)
    files = dict(re.findall(r"```(?:yaml|python)\n# (\S+)\n(.*?)```", section, flags=re.S))
    assert set(files) == {"hard_claims.props.yaml", "conftest.py", "test_hard_claims.py"}
    return {name: f"# {name}\n{body}" for name, body in files.items()}


@pytest.mark.slow
@pytest.mark.parametrize("broken", [False, True], ids=["good", "broken"])
def test_the_readme_plugin_example_passes_and_fails_as_it_should_from_the_wheel(wheel, tmp_path, broken):
    _, site = wheel
    assert ROOT not in tmp_path.parents
    good = "always: F_act <= F_max + 1e-9"
    for name, text in readme_plugin_example().items():
        if broken and name.endswith(".props.yaml"):
            assert good in text
            text = text.replace(good, "always: F_act <= 0.5")  # a robot that never pushes: false
        (tmp_path / name).write_text(text)
    env = {"PYTHONPATH": str(site)}
    where = run(["-c", "import proactive_hri.runtime.verify.pytest_plugin as p; print(p.__file__)"], tmp_path, env)
    assert where.stdout.strip() == str(site / PACKAGE / "runtime" / "verify" / "pytest_plugin.py"), where.stderr
    out = run(["-m", "pytest", "-q", "-p", "no:cacheprovider", "test_hard_claims.py"], tmp_path, env)
    if broken:
        assert out.returncode == 1 and "action_force_within_F_max: t = " in out.stdout, out.stdout + out.stderr
    else:
        assert out.returncode == 0 and "1 passed" in out.stdout, out.stdout + out.stderr
    assert "fixture 'scenario' not found" not in out.stdout and "DeadlineExceeded" not in out.stdout

