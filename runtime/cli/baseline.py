"""`proactive baseline [CONFIG] [--out DIR] [--json]`: the simulated human-human baseline and its report."""

from __future__ import annotations

import json
from pathlib import Path

from .kinds import expect_kind
from .outputs import distinct, own_folder

# Each handler imports its command's modules when it runs: a command loads only what it needs.

DEFAULT_CONFIG = "baseline/hh.yaml"  # under the shipped specs/


def add_arguments(p) -> None:
    p.add_argument("config", nargs="?", help="a baseline config (default: the shipped specs/baseline/hh.yaml)")
    p.add_argument("--out", metavar="DIR", default="out/baseline", help="write report.md, report.json and baseline.png here (default: out/baseline)")
    p.add_argument("--json", action="store_true", help="print every trial's row as JSON lines instead of the table")


def run(args) -> int:
    from ..baseline import load_baseline_config, markdown, plot, report_json, run_baseline, table
    from ..paths import specs_dir

    if args.config:
        expect_kind(args.config, "baseline", "baseline")
    out = own_folder(args.out, "--out", "rows.jsonl", "a baseline's report")
    path = args.config or specs_dir() / DEFAULT_CONFIG
    distinct([("--out", out / name) for name in ("report.md", "report.json", "baseline.png", "rows.jsonl")],
             {"CONFIG": path})
    config = load_baseline_config(path)
    rows = run_baseline(config)
    out.mkdir(parents=True, exist_ok=True)
    picture = plot(config, rows, Path(out) / "baseline.png")
    (Path(out) / "report.md").write_text(markdown(config, rows, picture.name), encoding="utf-8")
    (Path(out) / "report.json").write_text(json.dumps(report_json(config, rows), indent=2) + "\n", encoding="utf-8")
    (Path(out) / "rows.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows), encoding="utf-8")
    if args.json:
        for row in rows:
            print(json.dumps(row))
    else:
        print(table(config, rows))
        print(f"\nreport: {Path(out) / 'report.md'}")
    return 0
