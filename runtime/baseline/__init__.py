"""The simulated human-human baseline: two simulated partners carry the tray (plant/dyad.py), and the
figures are set beside the authors' human-human study. Config: specs/baseline/hh.yaml."""

from .config import BaselineConfig, load_baseline_config
from .report import markdown, plot, report_json, summary, table
from .runner import run_baseline, run_trial

__all__ = ["BaselineConfig", "load_baseline_config", "markdown", "plot", "report_json", "run_baseline", "run_trial", "summary", "table"]
