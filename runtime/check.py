"""Checking any kind of config, told apart by its content, as the command that uses it would (`proactive check`).

A chart is loaded, compiled and linted; a trial config is checked and built (its chart compiled
with the trial's overrides, its population loaded, a simulated plant assembled — a UR plant's
hardware config is checked, and nothing connects); a study config is expanded and every
behaviour it uses compiled; a population, a hardware config, an intent protocol and an intent
model (`.json`) are loaded. Every problem is one `file:line:col: message` line; exit 2 if any. A
shipped chart's parameter or transition without a `source:` is a warning. `sources_of` gives the
rows of `proactive check --sources`: each parameter and transition of a chart, each parameter of
a population, with its value and where it comes from.
"""

from __future__ import annotations

from pathlib import Path

from proactive_hri.plant.errors import PlantConfigError
from proactive_hri.plant.ur.config import HARDWARE, HardwareConfigError, load_hardware_config
from proactive_hri.config import fields, provenance
from proactive_hri.statecharts.lint import lint
from proactive_hri.statecharts.loader import load
from proactive_hri.config.source import SourceError, Where, load_yaml, read_regular

from .charts import search_path
from .paths import behaviours_dir, specs_dir
from .control.vocabulary import ROBOT_VOCABULARY
from .schemas import kind_of

# Each kind's checker imports its loader: checking one file loads only what its kind needs (a chart, no trial).

SUFFIXES = (".yaml", ".yml", ".json")

# What proactive itself writes that is no config (by file name and the keys it always has): `check
# DIR` on a work folder names and skips these; what else proactive writes (a verify counterexample,
# an intent dataset's trials and protocol, a trained model) is a config and is checked.
OWN_OUTPUTS = {
    "manifest.json": ({"study", "digest", "inputs"}, "a study's manifest, written by proactive study"),
    "report.json": ({"study", "digest", "rows"}, "a study's report, written by proactive study"),
    "dataset.json": ({"format", "columns", "trials"}, "an intent dataset's index, written by proactive intent collect"),
}
# What proactive prints with --json, which a user may save under any name (`run --json > r.json`):
# told by keys only it writes, which no config allows. The first match wins (replay's has run's keys).
PRINTED_OUTPUTS = (
    ({"trial", "outcome", "final_state", "duration_s", "transitions", "replay"},
     "a replayed trial's result, written by proactive replay --json"),
    ({"trial", "outcome", "final_state", "duration_s", "transitions"}, "a trial's result, written by proactive run --json"),
    ({"chart", "results", "procedure", "looks"}, "an estimate's report, written by proactive verify --estimate --json"),
    ({"chart", "results", "failed", "examples"}, "a verify report, written by proactive verify --json"),
    ({"study", "digest", "rows"}, "a study's report, written by proactive study"),
)
RECORDING = "a recording, written by proactive run --record or study"
OWN_KINDS = {what for _, what in OWN_OUTPUTS.values()} | {what for _, what in PRINTED_OUTPUTS} | {RECORDING}
MCAP_MAGIC = b"\x89MCAP"  # the first bytes of every MCAP file


def is_recording(path: Path) -> bool:
    """An MCAP file: a recording, never to be read as YAML (whose reader would name only its size or bytes)."""
    try:  # read_regular: a FIFO must not block the open or the read (the YAML reader then refuses it)
        return read_regular(path, len(MCAP_MAGIC))[:len(MCAP_MAGIC)] == MCAP_MAGIC
    except SourceError:  # unreadable or not a regular file: the reader that opens it says why
        return False


def files_of(paths) -> list[Path]:
    """The files named, folders expanded to the configs under them (sorted), but for those inside
    hidden folders (.git, .venv, .proactive's example database) and caches."""
    out = []
    for name in paths:
        path = Path(name)
        if path.is_dir():
            out += sorted(p for p in path.rglob("*") if p.suffix in SUFFIXES and not _hidden(p.relative_to(path))
                          and p.is_file())
        else:
            out.append(path)
    return out


def _hidden(relative: Path) -> bool:
    return any(part.startswith(".") or part == "__pycache__" for part in relative.parts[:-1])


def own_output(path: Path, tree) -> str | None:
    """What proactive wrote `path` as, if it is one of its own outputs (then it is no config to check)."""
    if not isinstance(tree, dict):
        return None
    known = OWN_OUTPUTS.get(path.name)
    if known is not None and known[0] <= set(tree):
        return known[1]
    return next((what for keys, what in PRINTED_OUTPUTS if keys <= set(tree)), None)


def shipped(path: Path) -> bool:
    """A chart or population proactive ships: each of its parameters and transitions names its source."""
    resolved = path.resolve()
    return any(resolved.is_relative_to(folder) for folder in (behaviours_dir(), specs_dir() / "humans"))


def _problems_of(exc: SourceError) -> list[str]:
    return [p.line() for p in getattr(exc, "problems", [exc])]


def _check_trial(path: Path) -> None:
    from .config import load_trial_config
    from .trial import build

    config = load_trial_config(path)
    if config.plant.get("kind", "sim") == "ur":
        from proactive_hri.plant.ur.factory import load_for_trial

        from .trial import trial_behaviour

        trial_behaviour(config)
        try:
            load_for_trial(config.plant)
        except PlantConfigError as exc:
            keys = exc.key.split(".") if exc.key else []  # an override's error is located at the override
            raise SourceError(str(exc), config.where("plant", *keys), key="plant") from None
        return
    _, _, _, plant, _ = build(config)
    plant.close()


def _check_study(path: Path) -> None:
    from .study.config import load_study_config

    load_study_config(path)


def _check_population(path: Path) -> None:
    from .partner_files import load_population

    load_population(str(path.resolve()), path.parent, Where(str(path), 1, 1), key="population")


def _check_hardware(path: Path) -> None:
    fields.require(HARDWARE, load_yaml(path), Where(str(path), 1, 1))
    try:
        load_hardware_config(path)
    except HardwareConfigError as exc:
        raise SourceError(str(exc)) from None


def _check_protocol(path: Path) -> None:
    """The protocol, then the first trial of each kind it runs (passive, active), built as `intent
    collect` builds it: a chart that does not compile is found here, not by the collection. An error
    located in the generated trial file is put at the section's `behaviour:` line."""
    import tempfile

    import yaml

    from .config import load_trial_config
    from .intent.protocol import load_protocol, plan
    from .trial import build

    protocol = load_protocol(path)
    firsts = {}
    for trial in plan(protocol):
        firsts.setdefault("passive" if trial.split != "active" else "active", trial)
    with tempfile.TemporaryDirectory() as folder:
        for section, trial in firsts.items():
            generated = Path(folder) / f"{trial.name}.yaml"
            generated.write_text(yaml.safe_dump(trial.trial_config(protocol), sort_keys=False), encoding="utf-8")
            try:
                _, _, _, plant, _ = build(load_trial_config(generated))
                plant.close()
            except SourceError as exc:
                if exc.where is not None and Path(exc.where.file) != generated:
                    raise
                at = protocol.raw[section].at("behaviour") if "behaviour" in protocol.raw[section] else None
                raise SourceError(f"{section}.behaviour: {exc.message}", at, key=f"{section}.behaviour") from None


def _check_model(path: Path) -> None:
    from .intent.model import load_model

    load_model(path)


def _check_baseline(path: Path) -> None:
    from .baseline import load_baseline_config

    load_baseline_config(path)


def _check_properties(path: Path) -> None:
    from .verify.properties import load_properties

    load_properties(path)


CHECKS = {"properties": _check_properties, "trial": _check_trial, "study": _check_study,
          "population": _check_population, "hardware": _check_hardware, "protocol": _check_protocol,
          "intent model": _check_model, "baseline": _check_baseline}


def check_file(path: Path) -> tuple[str, list[str], list[str]]:
    """(kind, error lines, warning lines) of one file."""
    if is_recording(path):
        return RECORDING, [], []
    try:
        tree = load_yaml(path)  # JSON is YAML: one reader, one set of bounds, for both
    except SourceError as exc:
        return "config", _problems_of(exc), []
    own = own_output(path, tree)
    if own is not None:
        return own, [], []
    kind = kind_of(tree)
    if kind == "chart":
        diagnostics = lint(path, ROBOT_VOCABULARY, search=search_path(), require_sources=shipped(path))
        return kind, [str(d) for d in diagnostics if d.severity == "error"], \
            [str(d) for d in diagnostics if d.severity != "error"]
    if kind == "JSON schema":
        return kind, [], []
    if kind is None:
        return "config", [f"{path}:1:1: cannot tell what kind of config this is (a chart has `statechart:`, a trial "
                          f"`behaviour:`, a study `roles:`, properties `properties:`, a population `size:` and `parameters:`, a hardware "
                          f"config `robot:`, an intent protocol `protocol:`, an intent model `coef`)"], []
    try:
        CHECKS[kind](path)
    except SourceError as exc:
        return kind, _problems_of(exc), []
    except PlantConfigError as exc:  # a plant or partner refusing a value the declarations passed
        return kind, [f"{path}: {exc}"], []
    return kind, [], []


def sources_of(path: Path) -> tuple[str, list[str], list[provenance.Row]]:
    """(kind, error lines, rows of the sources table) of one file; charts, populations, and study and baseline
    configs (their `roles:` entries and `sources:`) have rows."""
    try:
        tree = load_yaml(path)
    except SourceError as exc:
        return "config", _problems_of(exc), []
    kind = own_output(path, tree) or kind_of(tree) or "config"
    try:
        if kind == "chart":
            return kind, [], provenance.chart_rows(load(path, require_bound=False, search=search_path()))
        if kind == "population":
            from .partner_files import population_rows

            return kind, [], population_rows(path)
        if kind in ("study", "baseline"):
            from .study.rests_on import config_rows

            return kind, [], config_rows(tree)
    except SourceError as exc:  # a chart's problems come together: the first carries the others
        return kind, _problems_of(exc) + [other.line() for other in getattr(exc, "others", ())], []
    return kind, [], []
