"""`proactive ARGS` run in this process from a folder, with what a subprocess would give back: the exit
code, stdout and stderr (an argparse error's exit too). A flag's check costs milliseconds here and
seconds as a subprocess (the interpreter and the imports); one or two tests per command still run
the real `python -m proactive_hri` end to end."""

from __future__ import annotations

import contextlib
import io
import os
from types import SimpleNamespace

from proactive_hri.runtime.cli.main import main


def proactive(*args, cwd) -> SimpleNamespace:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.chdir(cwd), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([os.fspath(a) if isinstance(a, os.PathLike) else str(a) for a in args])
        except SystemExit as exc:  # argparse's usage errors
            code = exc.code if isinstance(exc.code, int) else 2
    return SimpleNamespace(returncode=code, stdout=out.getvalue(), stderr=err.getvalue())


def verify(*args, cwd) -> SimpleNamespace:
    return proactive("verify", *args, cwd=cwd)
