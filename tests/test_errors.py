"""One error root: every exception class proactive defines is a `ProactiveError` (proactive_hri/config/errors.py),
and the command line maps its two branches to their exit codes, one line each."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import pytest

from proactive_hri.config.errors import InputError, ProactiveError, RobotStopped

BY_DESIGN = {"_Terminated"}  # SIGTERM raised as a KeyboardInterrupt, so it stops a study as Ctrl-C does
OPTIONAL = ("playwright", "rtde_control", "rtde_receive", "dask", "distributed", "pyarrow", "matplotlib")


def modules():
    packages = [importlib.import_module(f"proactive_hri.{name}") for name in ("statecharts", "runtime", "plant")]
    infos = [info for package in packages for info in pkgutil.walk_packages(package.__path__, package.__name__ + ".")]
    for info in infos:
        if info.name.endswith("__main__"):  # runs the command line when imported
            continue
        try:
            yield importlib.import_module(info.name)
        except ImportError as exc:  # a module of an optional extra this install lacks
            if not any(name in str(exc) for name in OPTIONAL):
                raise


def defined_errors():
    seen = {}
    for module in modules():
        for name, value in vars(module).items():
            if (inspect.isclass(value) and issubclass(value, BaseException) and value.__module__ == module.__name__
                    and name not in BY_DESIGN):
                seen[f"{module.__name__}.{name}"] = value
    return seen


def test_every_error_proactive_defines_is_a_proactive_error():
    errors = defined_errors()
    assert len(errors) > 20, sorted(errors)
    strays = sorted(name for name, cls in errors.items() if not issubclass(cls, ProactiveError))
    assert not strays, strays


def test_user_errors_and_robot_stops_are_the_two_branches():
    from proactive_hri.plant.errors import PlantConfigError
    from proactive_hri.runtime.cli.errors import UserError
    from proactive_hri.runtime.study.runner import StudyError
    from proactive_hri.config.source import SourceError

    for cls in (SourceError, UserError, StudyError, PlantConfigError):
        assert issubclass(cls, InputError) and not issubclass(cls, RobotStopped)
    assert issubclass(PlantConfigError, ValueError)  # its built-in kind kept for callers that catch it


@pytest.mark.parametrize("error, code, line", [
    (lambda: __import__("proactive_hri.plant.errors", fromlist=["x"]).PlantConfigError("tray.mass: must be > 0"), 2,
     "proactive check: tray.mass: must be > 0"),
    (lambda: RobotStopped("link: the RTDE connection dropped"), 1,
     "proactive check: the robot stopped: link: the RTDE connection dropped"),
])
def test_the_command_line_prints_either_branch_as_one_line(monkeypatch, capsys, error, code, line):
    from proactive_hri.runtime.cli import main as cli

    def raises(args):
        raise error()

    add, _, doc = cli.COMMANDS["check"]
    monkeypatch.setitem(cli.COMMANDS, "check", (add, raises, doc))
    assert cli.main(["check", "x.yaml"]) == code
    assert capsys.readouterr().err.strip() == line
