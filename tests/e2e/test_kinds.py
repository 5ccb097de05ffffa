"""Every command that takes a file names a file of the wrong kind in one line: what it got, what it
wanted and which commands take what it got (as `proactive check` tells kinds apart)."""

import itertools
import os

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from proactive_hri.runtime.cli.kinds import NAMES
from proactive_hri.runtime.cli.main import main
from proactive_hri.runtime.intent.factory import DEFAULT_MODEL
from proactive_hri.runtime.paths import behaviours_dir, specs_dir

SPECS = specs_dir()
UR_TRIAL = SPECS / "trials" / "ur10e_kcg.yaml"

# one shipped file of every kind `check` knows
SAMPLES = {
    "chart": behaviours_dir() / "kcg.yaml",
    "trial": SPECS / "trials" / "kcg.yaml",
    "study": SPECS / "studies" / "paper.yaml",
    "properties": behaviours_dir() / "kcg.props.yaml",
    "population": SPECS / "humans" / "population.yaml",
    "hardware": SPECS / "hardware" / "ur10e.yaml",
    "protocol": SPECS / "intent" / "train.yaml",
    "intent model": DEFAULT_MODEL,
    "baseline": SPECS / "baseline" / "hh.yaml",
    "JSON schema": SPECS / "schemas" / "trial.json",
    "recording": None,  # made per test (fake_recording): MCAP's magic is what tells a recording
}


def fake_recording(folder):
    """A file that starts as every MCAP file does: a recording to every command but its readers."""
    path = folder / "trial.mcap"
    path.write_bytes(b"\x89MCAP0\r\n" + bytes(range(256)) * 8)
    return path


def sample(kind, folder):
    return fake_recording(folder) if kind == "recording" else SAMPLES[kind]

# how each command is called with a file where it wants one kind: (called as, wanted kind, argv)
COMMANDS = [
    ("run", "trial", lambda f, out: ["run", f]),
    ("run --hardware", "hardware", lambda f, out: ["run", UR_TRIAL, "--hardware", f, "--dry-run"]),
    ("study", "study", lambda f, out: ["study", f, "--out", out]),
    ("bench --study", "study", lambda f, out: ["bench", "--study", f]),
    ("verify", "chart", lambda f, out: ["verify", f, "--out", out]),
    ("verify --properties", "properties", lambda f, out: ["verify", "kcg", "--properties", f, "--out", out]),
    ("diagram", "chart", lambda f, out: ["diagram", f]),
    ("baseline", "baseline", lambda f, out: ["baseline", f, "--out", out]),
    ("intent collect", "protocol", lambda f, out: ["intent", "collect", f, "--out", out]),
    ("intent evaluate --model", "intent model", lambda f, out: ["intent", "evaluate", "--model", f, "--plot", ""]),
]
# the commands that read a recording (replay and export a study folder too)
READERS = [
    ("replay", "recording", lambda f, out: ["replay", f, "--plot", out / "replay.png"]),
    ("view", "recording", lambda f, out: ["view", f, "--port", "0"]),
    ("export", "recording", lambda f, out: ["export", f, "-o", out / "table.csv", "--format", "csv"]),
]

PAIRS = [(c, k) for c, k in itertools.product(COMMANDS + READERS, SAMPLES) if k != c[1]]


def _a(noun):
    return ("an " if noun[0] in "aeiou" else "a ") + noun


def one_line(argv, capsys) -> str:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert code == 2, err
    assert out == "" and len(err.splitlines()) == 1, err
    return err


def test_every_kind_has_a_sample():
    assert set(SAMPLES) == set(NAMES)


@pytest.mark.parametrize("command, kind", PAIRS, ids=[f"{c[0]}-{k}" for c, k in PAIRS])
def test_a_file_of_the_wrong_kind_is_one_line_naming_both(command, kind, capsys, tmp_path):
    called, wanted, argv = command
    err = one_line(argv(sample(kind, tmp_path), tmp_path / "out"), capsys)
    assert f"this is {_a(NAMES[kind])}, not {_a(NAMES[wanted])} ({called} takes {_a(NAMES[wanted])}" in err, err
    if kind != "JSON schema":
        assert "take" in err.split(";")[-1] and _a(NAMES[kind]) in err.split(";")[-1], err  # who takes it instead
    assert not (tmp_path / "out").exists()  # nothing written


@pytest.mark.parametrize("command", COMMANDS, ids=[c[0] for c in COMMANDS])
def test_a_folder_is_one_line(command, capsys, tmp_path):
    called, wanted, argv = command
    folder = tmp_path / "thing.yaml"
    folder.mkdir()
    err = one_line(argv(folder, tmp_path / "out"), capsys)
    assert "is a folder" in err and NAMES[wanted] in err, err


@pytest.mark.parametrize("command", COMMANDS, ids=[c[0] for c in COMMANDS])
def test_a_fifo_is_one_line_and_never_read(command, capsys, tmp_path):
    """A FIFO where a file goes would block the read forever: it is refused before anything opens it."""
    called, wanted, argv = command
    fifo = tmp_path / "thing.yaml"
    os.mkfifo(fifo)
    err = one_line(argv(fifo, tmp_path / "out"), capsys)
    assert "is not a regular file" in err and NAMES[wanted] in err and "file file" not in err, err


NOT_A_MAPPING = st.one_of(
    st.none(), st.lists(st.integers() | st.text(max_size=5), max_size=3), st.integers(), st.text(max_size=8),
)


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])  # capsys is read out after each example
@given(top=NOT_A_MAPPING, command=st.sampled_from(COMMANDS))
def test_a_file_that_is_not_a_mapping_is_one_line(top, command, capsys, tmp_path_factory):
    called, wanted, argv = command
    folder = tmp_path_factory.mktemp("top")
    path = folder / "file.yaml"
    path.write_text("" if top is None else yaml.safe_dump(top), encoding="utf-8")
    err = one_line(argv(path, folder / "out"), capsys)
    assert f"not {_a(NAMES[wanted])}" in err, err


# What proactive prints with --json, saved under a name of the user's: (the command, what it is)
PRINTED = {
    "run": ["run", SPECS / "trials" / "kcg.yaml", "--json"],
    "verify": ["verify", "kcg", "--examples", "1", "--no-plot", "--database", "", "--json"],
}


@pytest.fixture(scope="module")
def printed(tmp_path_factory):
    """Each of PRINTED's outputs as a user saves it: name -> its text."""
    import contextlib
    import io

    folder = tmp_path_factory.mktemp("printed")
    texts = {}
    for name, argv in PRINTED.items():
        buffer = io.StringIO()
        with contextlib.redirect_stdout(buffer), contextlib.redirect_stderr(io.StringIO()):
            assert main([str(a) for a in argv] + (["--out", str(folder / "cex")] if name == "verify" else [])) == 0
        texts[name] = buffer.getvalue()
    return texts


SAVED_AS = st.text(st.characters(codec="ascii", categories=["L", "N"]), min_size=1, max_size=12)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(which=st.sampled_from(sorted(PRINTED)), stem=SAVED_AS, suffix=st.sampled_from([".json", ".yaml", ""]),
       command=st.sampled_from(COMMANDS + READERS))
def test_a_saved_json_output_is_named_by_every_command(printed, which, stem, suffix, command, capsys, tmp_path_factory):
    """`run --json > anything`: no command reads its keys as a config's unknown ones; each names it."""
    called, wanted, argv = command
    folder = tmp_path_factory.mktemp("saved")
    path = folder / f"{stem}{suffix}"
    path.write_text(printed[which])
    err = one_line(argv(path, folder / "out"), capsys)
    assert f"written by proactive {which}" in err and "unknown key" not in err, err
    assert not (folder / "out").exists()


def test_check_skips_saved_outputs_and_recordings_and_still_checks_configs(printed, capsys, tmp_path):
    for name, text in printed.items():
        (tmp_path / f"mine-{name}.json").write_text(text)
    fake_recording(tmp_path)
    (tmp_path / "trial.yaml").write_text((SPECS / "trials" / "kcg.yaml").read_text())
    code = main(["check", str(tmp_path), str(tmp_path / "trial.mcap")])
    out, err = capsys.readouterr()
    assert code == 0 and out == "", out
    assert "checked 1 file: 0 errors" in err and "(3 of proactive's own outputs skipped)" in err, err
    assert "a recording, written by" in err and "a trial's result, written by proactive run --json" in err, err


KNOWN_KEYS = {"statechart", "coef", "properties", "study", "roles", "protocol", "baseline", "pairings", "size",
              "parameters", "robot", "trial", "behaviour", "$schema"}


@settings(max_examples=10, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(tree=st.dictionaries(st.from_regex(r"[a-z_]{1,8}", fullmatch=True).filter(lambda k: k not in KNOWN_KEYS),
                            st.integers(0, 9), min_size=1, max_size=3))
def test_verify_of_a_file_of_no_kind_says_what_is_wrong_with_it_as_a_chart(tree, capsys, tmp_path_factory):
    """Not 'no such properties file': the chart is read first, so its own problem is the line."""
    folder = tmp_path_factory.mktemp("nokind")
    path = folder / "mine.yaml"
    path.write_text(yaml.safe_dump(tree))
    err = one_line(["verify", path, "--out", folder / "out"], capsys)
    assert f"{path}:1:1: " in err and ("in a chart" in err or "missing `statechart:" in err), err
    assert "properties file" not in err, err
