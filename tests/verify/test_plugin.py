"""The pytest plugin as a user meets it: its docstring's example runs, and its hypothesis profile
is taken only when the user chose none."""

import ast
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from proactive_hri.runtime.paths import behaviours_dir
from proactive_hri.runtime.verify import pytest_plugin

CONFTEST = 'pytest_plugins = ["proactive_hri.runtime.verify.pytest_plugin"]\n'


# The variables by which hypothesis knows it runs on a CI machine (and then loads its `ci` profile).
CI_VARIABLES = ("CI", "__TOX_ENVIRONMENT_VARIABLE_ORIGINAL_CI", "TF_BUILD", "bamboo.buildKey", "BUILDKITE", "CIRCLECI",
                "CIRRUS_CI", "CODEBUILD_BUILD_ID", "GITHUB_ACTIONS", "GITLAB_CI", "HEROKU_TEST_RUN_ID", "TEAMCITY_VERSION")


def pytest_in(folder: Path, *args, env_extra=None):
    """pytest in `folder` as on a developer's machine (not a CI one), unless `env_extra` says otherwise."""
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("PYTEST_", "HYPOTHESIS")) and k not in CI_VARIABLES}
    env.update(env_extra or {})
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *args], cwd=folder,
                          capture_output=True, text=True, timeout=600, env=env)


def docstring_example() -> str:
    doc = ast.get_docstring(ast.parse(Path(pytest_plugin.__file__).read_text()))
    block = re.search(r"\n\n((?:    .*\n|\n)+)", doc + "\n").group(1)
    return "\n".join(line[4:] for line in block.splitlines()) + "\n"


@pytest.mark.slow
def test_the_docstring_example_runs_as_written(tmp_path):
    (tmp_path / "conftest.py").write_text(CONFTEST)
    (tmp_path / "test_hard.py").write_text(docstring_example())
    shutil.copy(behaviours_dir() / "hard.props.yaml", tmp_path / "hard.props.yaml")
    out = pytest_in(tmp_path, "test_hard.py")
    assert out.returncode == 0 and "1 passed" in out.stdout, out.stdout + out.stderr


PROBE = """from hypothesis import settings

def test_profile():
    print("PROFILE", settings.get_current_profile_name(), settings.default.deadline)
"""


@pytest.mark.parametrize("args, wanted", [((), "PROFILE proactive None"),
                                          (("--hypothesis-profile", "default"), "PROFILE default 0:00:00.200000")])
def test_the_plugin_takes_its_profile_only_when_none_was_chosen(tmp_path, args, wanted):
    (tmp_path / "conftest.py").write_text(CONFTEST)
    (tmp_path / "test_probe.py").write_text(PROBE)
    out = pytest_in(tmp_path, "-s", "test_probe.py", *args)
    assert out.returncode == 0 and wanted in out.stdout, out.stdout + out.stderr


def test_on_a_ci_machine_hypothesis_s_own_ci_profile_is_kept(tmp_path):
    # hypothesis loads `ci` by itself there; it has no deadline either, and derandomizes as CI wants.
    (tmp_path / "conftest.py").write_text(CONFTEST)
    (tmp_path / "test_probe.py").write_text(PROBE)
    out = pytest_in(tmp_path, "-s", "test_probe.py", env_extra={"CI": "true"})
    assert out.returncode == 0 and "PROFILE ci None" in out.stdout, out.stdout + out.stderr


def test_a_profile_loaded_before_the_plugin_is_kept(tmp_path):
    (tmp_path / "conftest.py").write_text("from hypothesis import settings\n"
                                          "settings.register_profile('mine', max_examples=7)\n"
                                          "settings.load_profile('mine')\n" + CONFTEST)
    (tmp_path / "test_probe.py").write_text(PROBE)
    out = pytest_in(tmp_path, "-s", "test_probe.py")
    assert out.returncode == 0 and "PROFILE mine 0:00:00.200000" in out.stdout, out.stdout + out.stderr


def test_loading_the_plugin_imports_neither_hypothesis_nor_the_runtime():
    # pytest loads the plugin before it knows whether a test uses it; the fixtures import what they need.
    probe = ("import sys, proactive_hri.runtime.verify.pytest_plugin\n"
             "print(sorted({m.split('.')[0] for m in sys.modules} & {'hypothesis', 'numpy', 'pymunk', 'statemachine'}),"
             " 'proactive_hri.runtime.trial' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=60)
    assert out.stdout.split() == ["[]", "False"], out.stdout + out.stderr


REWRITE_PROBE = """import hypothesis.core


def test_where_hypothesis_came_from():
    print("LOADER", type(hypothesis.core.__spec__.loader).__name__)


def test_a_users_assert_still_explains_itself():
    pair = [1, 2]
    assert pair == [1, 3]
"""


@pytest.mark.parametrize("conftest, loader", [(CONFTEST, "SourceFileLoader"), ("", "AssertionRewritingHook")],
                         ids=["with the plugin", "without"])
def test_hypothesis_is_imported_without_assertion_rewriting_and_a_users_test_with_it(tmp_path, conftest, loader):
    # pytest rewrites a plugin distribution's every module: hypothesis's 80, redone on each run that
    # writes no bytecode (about 1 s of CPU); the user's own test keeps its explained asserts.
    (tmp_path / "conftest.py").write_text(conftest)
    (tmp_path / "test_probe.py").write_text(REWRITE_PROBE)
    out = pytest_in(tmp_path, "-s", "test_probe.py")
    assert f"LOADER {loader}" in out.stdout, out.stdout + out.stderr
    assert "1 failed, 1 passed" in out.stdout and "assert [1, 2] == [1, 3]" in out.stdout, out.stdout


PER_PROPERTY_PROPS = """behaviour: kcg
given:
  robot_goal: [g1, g2, g3]
  partner: {kind: human, commitment: none, subject: typical}
  seed: [0, 65535]
  duration: 8
properties:
  force_within_F_max:
    always: F_act <= F_max + 1e-9
  force_small:
    always: F_act <= LIMIT
"""

PER_PROPERTY_TEST = """from pathlib import Path

import pytest
from hypothesis import given, seed, settings

from proactive_hri.runtime.verify import load_properties, runner, scenarios

CLAIMS = load_properties(Path(__file__).with_name("claims.props.yaml"))


@pytest.mark.parametrize("name", [p.name for p in CLAIMS.properties])
@settings(max_examples=10)
@seed(0)
@given(scenario=scenarios(CLAIMS))
def test_each(name, scenario, property_holds):
    property_holds(CLAIMS, name, scenario)


def test_zz_the_properties_shared_their_trials():
    print("TRIALS", len(runner._CACHE))
"""


@pytest.mark.slow
@pytest.mark.parametrize("limit, wanted", [("1e9", "3 passed"), ("0.5", "1 failed, 2 passed")], ids=["good", "broken"])
def test_a_test_per_property_shares_its_trials_and_fails_alone(tmp_path, limit, wanted):
    (tmp_path / "conftest.py").write_text(CONFTEST)
    (tmp_path / "claims.props.yaml").write_text(PER_PROPERTY_PROPS.replace("LIMIT", limit))
    (tmp_path / "test_claims.py").write_text(PER_PROPERTY_TEST)
    out = pytest_in(tmp_path, "-s", "test_claims.py")
    assert wanted in out.stdout, out.stdout + out.stderr
    trials = int(re.search(r"TRIALS (\d+)", out.stdout).group(1))
    if limit == "1e9":
        assert 1 <= trials <= 10  # one trial per scenario, not one per scenario and property (about 20)
    else:
        assert "test_each[force_small]" in out.stdout and "force_small: t = " in out.stdout
