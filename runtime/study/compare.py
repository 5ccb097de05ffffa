"""`--compare SIMDIR`: a simulated study's rows of the same plan, for the report's comparison column.

SIMDIR is a study folder (`proactive study` wrote it) of the plan this config makes: every row it
holds is verified as the study's own are (`log.check_log` with `runner.Planned`), so a row of another
seed, another role table or another sweep under the same trial id is refused, not compared. The
report (report.py) counts, beside each figure of this study's rows, the same figure over the
simulated rows of exactly the same trial ids.
"""

from __future__ import annotations

import json
from pathlib import Path

from .config import StudyConfig
from .log import RESULTS, LogError, check_log
from .runner import MANIFEST, Planned, StudyError


def load_compare(config: StudyConfig, simdir: Path) -> list[dict]:
    """SIMDIR's verified rows, in the plan's order, or a StudyError (one line naming SIMDIR): not a
    study folder, a damaged manifest, a robot study's folder, no results, or a line that is not a
    row of this plan."""
    simdir = Path(simdir)
    if not simdir.is_dir():
        raise StudyError(f"--compare {simdir}: not a folder (a simulated study's folder of the same plan)")
    try:
        manifest = json.loads((simdir / MANIFEST).read_text())
    except FileNotFoundError:
        raise StudyError(f"--compare {simdir}: no {MANIFEST}; not a study's folder") from None
    except (OSError, UnicodeDecodeError, ValueError):
        raise StudyError(f"--compare {simdir}: {MANIFEST} is damaged") from None
    if not isinstance(manifest, dict):
        raise StudyError(f"--compare {simdir}: {MANIFEST} is damaged")
    if manifest.get("plant", "sim") != "sim":
        raise StudyError(f"--compare {simdir}: holds a robot study's trials, not a simulated study's")
    if not (simdir / RESULTS).exists():
        raise StudyError(f"--compare {simdir}: no {RESULTS}; the simulated study has no results yet")
    try:
        check = check_log(simdir / RESULTS, Planned(config))
    except (LogError, OSError) as exc:
        raise StudyError(f"--compare {simdir}: {exc}") from None
    if check.rejected:
        first = check.rejected[0]
        more = f" ({len(check.rejected) - 1} more lines refused)" if len(check.rejected) > 1 else ""
        raise StudyError(f"--compare {simdir}: {RESULTS}:{first.line}: {first.reason}{more}: "
                         "not a row of this study's plan")
    if not check.rows:
        raise StudyError(f"--compare {simdir}: {RESULTS} holds no rows")
    return [check.rows[trial] for trial in config.task_ids() if trial in check.rows]
