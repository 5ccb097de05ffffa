"""Recordings and exports as a user makes them: `proactive run --record`, `proactive export`, in a
folder outside the checkout, read back with the `mcap` package's own reader and ROS 2 decoder."""

import errno
import hashlib
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from proactive_hri.runtime.paths import specs_dir
from proactive_hri.runtime.recording import CHANNELS

README = Path(__file__).resolve().parents[2] / "README.md"
KCG = specs_dir() / "trials" / "kcg.yaml"
SMALL = Path(__file__).resolve().parents[1] / "study" / "small.yaml"
WRENCHES = ("/wrench/robot/raw", "/wrench/human/raw", "/wrench/robot/filtered", "/wrench/human/filtered")

pytestmark = pytest.mark.slow


def proactive(*args, cwd):
    return subprocess.run([sys.executable, "-m", "proactive_hri", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


def readme_section() -> str:
    text = README.read_text()
    return text[text.index("\n## Recordings\n"):text.index("\n## ", text.index("\n## Recordings\n") + 5)]


def readme_channels() -> list[tuple[str, str, str, str, str]]:
    """(topic, message type, encoding, rate, units) of each row of the README's channel table."""
    rows = []
    for line in readme_section().splitlines():
        m = re.match(r"\| `([^`]+)` \| `([^`]+)` \((\w+)\) \| ([^|]+) \| ([^|]+) \|", line)
        if m:
            rows.append(tuple(g.strip() for g in m.groups()))
    return rows


def readme_columns(kind: str) -> list[str]:
    """The backticked column names of the README's export bullet for `kind` (A study folder, A recording)."""
    section = readme_section()
    start = section.index(f"- **{kind}**")
    end = section.find("\n- **", start + 1)
    bullet = section[start:end if end > 0 else section.index("\n\n", start)]
    return re.findall(r"`([^`]+)`", bullet.split("columns in this order:", 1)[1].split(" — ")[0].split(". A file")[0])


def test_the_readme_lists_the_channels_the_writer_writes():
    assert readme_channels() == [(c.topic, c.schema, c.encoding, c.rate, c.units) for c in CHANNELS]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    folder = tmp_path_factory.mktemp("user")  # outside the checkout
    mcap = proactive("run", KCG, "--record", "kcg.mcap", "--json", cwd=folder)
    assert mcap.returncode == 0, mcap.stderr
    csv = proactive("run", KCG, "--record", "kcg.csv", cwd=folder)
    assert csv.returncode == 0, csv.stderr
    again = proactive("run", KCG, "--record", "again.mcap", cwd=folder)
    assert again.returncode == 0, again.stderr
    return folder, json.loads(mcap.stdout)


def test_the_same_trial_records_the_same_bytes(recorded):
    folder, _ = recorded
    assert (folder / "kcg.mcap").read_bytes() == (folder / "again.mcap").read_bytes()


def test_the_mcap_reader_finds_the_documented_channels_and_a_message_per_period(recorded):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    folder, _ = recorded
    header, *rows = (folder / "kcg.csv").read_text().splitlines()
    names = header.split(",")
    values = np.array([[float(v) for v in row.split(",")[:names.index("intent")]] for row in rows])
    with (folder / "kcg.mcap").open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        channels = sorted((c.topic, summary.schemas[c.schema_id].name, c.message_encoding)
                          for c in summary.channels.values())
        assert channels == sorted((t, m, e) for t, m, e, _, _ in readme_channels())
        assert reader.get_header().profile == "ros2"
        decoded = {topic: [] for topic in WRENCHES}
        for _, channel, message, ros in reader.iter_decoded_messages(topics=list(WRENCHES)):
            decoded[channel.topic].append((message.log_time, ros.header.stamp.sec, ros.header.stamp.nanosec,
                                           ros.header.frame_id, ros.wrench.force.x, ros.wrench.force.y,
                                           ros.wrench.torque.z))
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    periods = len(rows)
    assert periods > 1000  # more than one chunk
    for topic, messages in decoded.items():
        assert len(messages) == periods, topic  # one message per 500 Hz period
        log = np.array([m[0] for m in messages])
        assert log.tolist() == [k * 2_000_000 for k in range(periods)]  # every period, on the loop's clock
        stamps = np.array([m[1] * 10**9 + m[2] for m in messages])
        assert {m[3] for m in messages} == {"task"}
        if topic.endswith("/raw"):  # the reading's time: the 200 Hz sensor's, never after the period
            assert np.all(np.diff(stamps) >= 0) and np.all(stamps <= log) and 0.3 < len(set(stamps)) / periods < 0.5
        else:
            assert stamps.tolist() == log.tolist()
    for topic, prefix in (("/wrench/robot/filtered", "FR"), ("/wrench/human/filtered", "FH")):
        got = np.array([m[4:] for m in decoded[topic]])
        want = values[:, [names.index(f"{prefix}_{a}") for a in ("x", "y", "tz")]]
        assert np.array_equal(got, want), topic  # the same trial's CSV, bit for bit
    assert set(metadata) == {"config", "outcome"}


def test_metadata_holds_the_config_and_outcome(recorded):
    from proactive_hri.runtime.recording import read_recording

    folder, summary = recorded
    recording = read_recording(folder / "kcg.mcap")
    config, outcome = recording.metadata["config"], recording.metadata["outcome"]
    assert json.loads(outcome["summary"]) == summary and outcome["class"] == summary["class"] == "success"
    assert config["config_text"] == KCG.read_text() and config["behaviour"] == "kcg"
    assert config["seed"] == str(summary["seed"])
    charts = json.loads(config["charts"])
    assert {Path(p).name for p in charts} >= {"kcg.yaml", "common.yaml"}
    for file, chart in charts.items():
        assert chart["text"] == Path(file).read_text()
    model = json.loads(config["intent_model"])
    assert model["sha256"] == hashlib.sha256(Path(model["file"]).read_bytes()).hexdigest()
    parameters = json.loads(config["parameters"])
    assert parameters["T_transient"] == 0.2  # every parameter, resolved (the paper's 0.2 s)
    transitions = recording.messages("/hlc/transition")
    assert [[t["source"], t["target"]] for t in transitions] == [s[1:] for s in summary["transitions"]]


def test_a_recording_exports_one_row_per_period_with_the_documented_columns(recorded):
    import pyarrow.parquet as pq

    folder, _ = recorded
    out = proactive("export", "kcg.mcap", "--format", "parquet", cwd=folder)
    assert out.returncode == 0, out.stderr
    table = pq.read_table(folder / "kcg.parquet")
    documented = readme_columns("A recording")
    goals = [f"score_g{g}" for g in (1, 2, 3)]
    assert table.column_names == [c for name in documented for c in (goals if name == "score_g<N>" else [name])]
    rows = (folder / "kcg.csv").read_text().splitlines()[1:]
    assert table.num_rows == len(rows)
    assert table.column("state").to_pylist()[-1] == rows[-1].rsplit(",", 1)[1]


def test_a_cut_recording_is_one_line_from_export(recorded):
    folder, _ = recorded
    data = (folder / "kcg.mcap").read_bytes()
    (folder / "cut.mcap").write_bytes(data[:len(data) // 2])
    out = proactive("export", "cut.mcap", "--format", "csv", cwd=folder)
    assert out.returncode == 2 and out.stdout == ""
    assert len(out.stderr.splitlines()) == 1 and "cut.mcap: not a whole MCAP recording" in out.stderr
    assert not (folder / "cut.csv").exists()


def test_record_refuses_an_unknown_suffix_before_the_trial(tmp_path):
    out = proactive("run", KCG, "--record", "x.mcp", cwd=tmp_path)
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.strip() == "proactive run: --record x.mcp: unknown format '.mcp' (one of: .csv, .mcap)"


def test_a_disk_without_room_is_refused_before_the_trial(tmp_path, monkeypatch, capsys):
    import shutil

    from proactive_hri.runtime.cli import export, main

    monkeypatch.chdir(tmp_path)
    ran = []
    monkeypatch.setattr("proactive_hri.runtime.trial.run_trials", lambda *a, **k: ran.append(1))
    monkeypatch.setattr(export.shutil, "disk_usage", lambda p: shutil._ntuple_diskusage(10**9, 10**9 - 1000, 1000))
    assert main.main(["run", str(KCG), "--record", "k.mcap"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("proactive run: --record k.mcap: 0.0 MB free on its disk") and not ran


def test_a_write_that_fails_after_the_trial_keeps_its_outcome(tmp_path, monkeypatch, capsys):
    from proactive_hri.runtime.cli import main
    from proactive_hri.runtime.control.recorder import Recorder

    def full(self, path, *args):
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(Recorder, "write", full)
    assert main.main(["run", str(KCG), "--record", "k.mcap", "--json"]) == 1
    out = capsys.readouterr()
    assert json.loads(out.out)["goal_reached"] == "g2"  # the trial's outcome, printed
    assert out.err == "proactive run: cannot write k.mcap: No space left on device\n"


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("study")
    out = proactive("study", SMALL, "--out", "s", "--workers", "1", "--quiet", cwd=folder)
    assert out.returncode == 0, out.stderr
    return folder


def test_a_study_exports_one_row_per_trial_with_the_documented_columns(study):
    import pyarrow.parquet as pq

    out = proactive("export", "s", "--format", "parquet", "-o", "trials.parquet", cwd=study)
    assert out.returncode == 0, out.stderr
    table = pq.read_table(study / "trials.parquet")
    rows = [json.loads(line) for line in (study / "s" / "results.jsonl").read_text().splitlines()]
    assert table.num_rows == len(rows) == 6
    tags = ("agreement", "disagreement", "perception")  # the small study's charts count these
    expanded = {"dwell_<tag>_s": [f"dwell_{t}_s" for t in tags], "visits_<tag>": [f"visits_{t}" for t in tags]}
    assert table.column_names == [c for name in readme_columns("A study folder") for c in expanded.get(name, [name])]
    assert table.column("id").to_pylist() == [r["id"] for r in rows]
    assert table.column("duration_s").to_pylist() == [r["duration_s"] for r in rows]
    assert table.column("dwell_agreement_s").to_pylist() == [r["dwell_s"].get("agreement") for r in rows]


def test_a_damaged_row_is_left_out_and_named(study, tmp_path):
    import shutil

    shutil.copytree(study / "s", tmp_path / "s")
    log = tmp_path / "s" / "results.jsonl"
    lines = log.read_text().splitlines()
    lines[2] = lines[2].replace('"switches": ', '"switches": 1')  # the checksum no longer matches
    log.write_text("\n".join(lines) + "\n")
    out = proactive("export", "s", "--format", "csv", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stderr.splitlines() == [f"proactive export: 1 line of {Path('s') / 'results.jsonl'} is not a verified "
                                       "row and is left out (line 3: trial " + json.loads(lines[2])["id"]
                                       + ": checksum does not match)"]
    assert len((tmp_path / "s" / "results.csv").read_text().splitlines()) == 1 + 5


def test_parquet_without_pyarrow_says_how_to_install(study, monkeypatch, capsys):
    from proactive_hri.runtime.cli import main

    monkeypatch.setitem(sys.modules, "pyarrow", None)
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    assert main.main(["export", str(study / "s"), "-o", str(study / "x.parquet")]) == 2
    assert capsys.readouterr().err == ("proactive export: --format parquet needs pyarrow: pip install "
                                       "'proactive-hri[export]' (or --format csv, which needs nothing)\n")
