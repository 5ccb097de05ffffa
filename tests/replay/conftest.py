"""What the replay tests share: `proactive` in this process (fast) and as a user runs it (a subprocess),
both from a folder outside the checkout."""

import json
import subprocess
import sys

import pytest

from proactive_hri.runtime.cli.main import main


@pytest.fixture
def cli(tmp_path, monkeypatch, capsys):
    """`cli(*args)` -> (exit code, stdout, stderr) of `proactive ARGS` run in tmp_path."""
    monkeypatch.chdir(tmp_path)

    def run(*args):
        code = main([str(a) for a in args])
        out, err = capsys.readouterr()
        return code, out, err

    return run


def proactive(*args, cwd):
    return subprocess.run([sys.executable, "-m", "proactive_hri", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


def as_json(out: str):
    return json.loads(out)
