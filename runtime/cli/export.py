"""`proactive export` and the checks `run --record` makes before a trial.

A study folder exports one row per trial, from the rows its results log verifies; a recording
exports one row per period. Columns are flat and named with their unit (`duration_s`, `x_m`).
Parquet goes through pyarrow (the `export` extra); CSV needs nothing.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import sys
from pathlib import Path

from proactive_hri.config.wording import counted

from .errors import UserError
from .outputs import distinct, writable_file

# Each handler imports its command's modules when it runs: a command loads only what it needs.

RECORD_FORMATS = ("csv", "mcap")
FORMATS = ("parquet", "csv")
# A recorded period takes about 0.45 kB in an MCAP file (zstd chunks and their message indexes)
# and 0.35 kB as CSV (`proactive bench --record`); twice that is asked to be free before a trial,
# so a nearly full disk is refused before it, not after.
BYTES_PER_PERIOD = {"mcap": 900, "csv": 700}


def add_arguments(p) -> None:
    p.add_argument("source", metavar="DIR|RECORDING",
                   help="a study folder (its results.jsonl: one row per trial) or a recording (.mcap: one row per period)")
    p.add_argument("--format", choices=FORMATS, default="parquet", help="parquet (needs pyarrow) or csv")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="where to write (default: beside the source, DIR/results.FORMAT or RECORDING.FORMAT)")


def check_record(name: str, periods: int) -> None:
    """`run --record NAME`: a format the suffix names, a folder it can be written in, and room on
    its disk for `periods` recorded periods; one line before the trial otherwise."""
    path = writable_file(name, "--record", RECORD_FORMATS)
    short = too_little_room(path, periods)
    if short:
        raise UserError(f"--record {name}: {short}")


def too_little_room(path: Path, periods: int) -> str | None:
    """Why a recording of `periods` periods may not fit on `path`'s disk, or None."""
    need = periods * BYTES_PER_PERIOD[path.suffix.lower().lstrip(".")]
    free = shutil.disk_usage(path.parent if str(path.parent) else ".").free
    return f"{free / 1e6:.1f} MB free on its disk, a trial of {periods} periods may need {need / 1e6:.1f} MB" \
        if free < need else None


def run(args) -> int:
    source = Path(args.source)
    if source.is_dir():
        read, default, table_of = source / "results.jsonl", source / f"results.{args.format}", study_table
    elif source.suffix.lower() == ".mcap":
        read, default, table_of = source, source.with_suffix(f".{args.format}"), recording_table
    elif source.exists():
        from .kinds import expect_recording

        expect_recording(source, "export", "a recording (.mcap) or a study folder")
        raise UserError(f"{source}: neither a study folder nor a recording (.mcap)")
    else:
        raise UserError(f"{source}: no such folder or recording")
    output = Path(args.output) if args.output not in (None, "-") else default
    writable_file(str(output), "-o")  # before the source is read
    distinct({"-o": output}, {"SOURCE": read})
    table = table_of(source)
    rows = len(next(iter(table.values()))) if table else 0
    part = output.with_name(output.name + ".part")  # renamed into place when whole: a file there before is kept until then
    try:
        (write_parquet if args.format == "parquet" else write_csv)(table, part)
        os.replace(part, output)
    finally:
        part.unlink(missing_ok=True)
    print(f"{counted(rows, 'row')}, {counted(len(table), 'column')} written to {output}")
    return 0


def study_table(folder: Path) -> dict[str, list]:
    """One row per verified trial row of `folder/results.jsonl`, flattened (`flat_row`)."""
    from ..study.log import RESULTS, LogError, check_log

    log = folder / RESULTS
    if not log.is_file():
        raise UserError(f"{folder}: not a study folder (no results.jsonl)")
    try:
        check = check_log(log)
    except LogError as exc:
        raise UserError(str(exc)) from None
    if check.rejected:
        first = check.rejected[0]
        one = len(check.rejected) == 1
        print(f"proactive export: {counted(len(check.rejected), 'line')} of {log} "
              f"{'is not a verified row and is' if one else 'are not verified rows and are'} left out "
              f"(line {first.line}: {first.reason})", file=sys.stderr)
    rows = [flat_row(row) for row in check.rows.values()]
    names = list(dict.fromkeys(name for row in rows for name in row))
    return {name: [row.get(name) for row in rows] for name in names}


UNITS = ("_s", "_N")  # the unit suffixes study rows use


def flat_row(row: dict) -> dict:
    """A study row as flat columns: a table becomes a column per entry, its unit last
    (`dwell_s: {agreement: ..}` -> `dwell_agreement_s`; `visits.agreement` -> `visits_agreement`); a
    list becomes its JSON text; the checksum, which only the log reads, is left out."""
    out = {}
    for name, value in row.items():
        if name == "checksum":
            continue
        if isinstance(value, dict):
            unit = next((u for u in UNITS if name.endswith(u)), "")
            stem = name[:len(name) - len(unit)]
            for key, inner in value.items():
                out[f"{stem}_{key}{unit}"] = json.dumps(inner) if isinstance(inner, (dict, list)) else inner
        elif isinstance(value, list):
            out[name] = json.dumps(value)
        else:
            out[name] = value
    return out


def recording_table(path: Path) -> dict:
    from ..recording import RecordingError, read_recording

    try:
        return read_recording(path).table()
    except RecordingError as exc:
        raise UserError(str(exc)) from None


def write_parquet(table: dict, output: Path) -> None:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise UserError("--format parquet needs pyarrow: pip install 'proactive-hri[export]' "
                        "(or --format csv, which needs nothing)") from None
    columns = {}
    for name, values in table.items():
        try:
            columns[name] = pa.array(values)
        except (pa.ArrowInvalid, pa.ArrowTypeError):  # mixed kinds in one column: kept as text
            columns[name] = pa.array([None if v is None else str(v) for v in values])
    pq.write_table(pa.table(columns), output)


def write_csv(table: dict, output: Path) -> None:
    names = list(table)
    columns = [v.tolist() if hasattr(v, "tolist") else v for v in table.values()]
    with output.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(names)
        for row in zip(*columns):
            writer.writerow(["" if v is None else repr(v) if isinstance(v, float) else v for v in row])
