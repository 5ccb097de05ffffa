"""The live view without a browser: the publisher the loop calls, the server's JSON and stream, a
client that never reads, the Stop action's guards, a recording as a source, and the command
line's bad input as one line."""

from __future__ import annotations

import json
import re
import socket
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from proactive_hri.runtime.config import load_trial_config
from proactive_hri.runtime.control.recorder import COLUMNS
from proactive_hri.runtime.live import FRAME_FIELDS, LiveError, LiveView, Publisher, RecordingSource, parse_address
from proactive_hri.runtime.live.frames import RING_SECONDS, FRAME_RATE, active_states
from proactive_hri.runtime.recording import read_recording
from proactive_hri.runtime.trial import run_trial

from .conftest import ROOT, TRIALS, proactive, url_from

PAGE = ROOT / "runtime" / "live" / "page"


def _kcg(**changes):
    config = load_trial_config(TRIALS / "kcg.yaml")
    for key, value in changes.items():
        setattr(config, key, value)
    return config


def _get(url: str):
    with urllib.request.urlopen(url, timeout=10) as r:
        return r.status, r.headers.get("Content-Type"), r.read()


def _post(url: str, headers=None):
    request = urllib.request.Request(url, data=b"", method="POST", headers=headers or {})
    try:
        with urllib.request.urlopen(request, timeout=10) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as exc:
        return exc.code, json.loads(exc.read())


class _Loop:
    """What the publisher reads of the loop: its machine (None before the grasp), whose `leaf` is the state."""

    def __init__(self):
        self.machine = None

    def enter(self, leaf):
        self.machine = type("Machine", (), {"leaf": leaf})()


def _row(t: float) -> tuple:
    values = [0.0] * len(COLUMNS)
    values[0] = t
    values[COLUMNS.index("FH_x")], values[COLUMNS.index("FH_y")] = 3.0, 4.0
    values[COLUMNS.index("intent")] = 1
    return tuple(values)


# ---- the publisher ----
def test_a_reader_that_falls_behind_loses_frames_never_periods():
    """The ring holds RING_SECONDS of frames: a reader that comes back later is told how many it
    missed; the publisher saw every state change."""
    pub = Publisher(control_rate=500.0, hlc_rate=50.0)
    assert pub.every == 10
    loop = _Loop()
    periods = int((RING_SECONDS + 10) * 500)
    for k in range(0, periods, pub.every):
        if k == 1000:
            loop.enter("a.b")
        pub(_row(k / 500), loop)
    assert pub.periods == periods - pub.every + 1
    assert pub.transitions() == [(0.0, "waiting for grasp"), (2.0, "a.b")]
    frames, after, dropped = pub.frames_after(0)
    assert len(frames) == RING_SECONDS * FRAME_RATE and dropped == pub.seq - len(frames) == 10 * FRAME_RATE
    assert after == pub.seq
    assert pub.frames_after(after) == ([], after, 0)
    last = dict(zip(FRAME_FIELDS, frames[-1]))
    assert last["F_H"] == 5.0 and last["intent"] == "g2" and last["state"] == "a.b"


def test_the_publisher_falls_on_every_hlc_tick():
    assert Publisher(500.0, hlc_rate=50.0).every == 10
    assert Publisher(500.0, hlc_rate=100.0).every == 5
    assert Publisher(1000.0, hlc_rate=40.0).every == 5  # gcd(20, 25)
    assert Publisher(500.0).every == 10


def test_finish_gives_the_outcome():
    pub = Publisher(control_rate=500.0)
    pub(_row(0.0), _Loop())
    assert pub.snapshot()["outcome"] is None and pub.snapshot()["state"] == "waiting for grasp"
    pub.finish({"outcome": "nominal"})
    assert pub.snapshot()["outcome"] == {"outcome": "nominal"} and pub.ended.is_set()


def test_active_states_are_the_leaf_and_its_compounds():
    assert active_states("commit.carry.push") == ["commit", "commit.carry", "commit.carry.push"]
    assert active_states("waiting for grasp") == ["waiting for grasp"] and active_states(None) == []


# ---- the server ----
def test_a_client_that_never_reads_does_not_hold_the_loop():
    """A stream whose reader stalls: the trial still runs every period, its rows the same as a run
    with no page at all, the stalled stream gets fewer frames than were published, and the loop's
    own CPU time stays within generous bounds of the run without a page (no timing asserted finer)."""
    config = _kcg(duration=30.0)
    config.partner = {**config.partner, "profile": [[0.0, 0.0], [60.0, 0.0]]}  # never grasps: all 30 s run
    plain = run_trial(config)
    with LiveView() as view:
        publisher = view.attach(config, pace=0.0)
        stalled = socket.socket()
        stalled.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 2048)
        stalled.connect(("127.0.0.1", view.port))
        stalled.sendall(b"GET /events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
        deadline = time.monotonic() + 20
        while not view.clients and time.monotonic() < deadline:
            time.sleep(0.01)
        assert view.clients, "the stream never opened"
        start = time.thread_time()
        watched = run_trial(config, observer=publisher)
        watched_cpu = time.thread_time() - start
        publisher.finish(watched.summary())
        client = view.clients[0]
        assert client.sent < publisher.seq, "the stalled reader got every frame: the test stalled nothing"
        stalled.close()
    start = time.thread_time()
    run_trial(config)
    plain_cpu = time.thread_time() - start
    assert watched.end.steps == plain.end.steps == 15000
    assert watched.end.steps - publisher.every < publisher.periods <= watched.end.steps  # published to the end
    assert (watched.recorder.data == plain.recorder.data).all()
    assert watched_cpu < 2 * plain_cpu + 0.5


def test_state_and_stream_of_a_running_trial(tmp_path):
    """`/state` answers JSON whose time advances; `/events` opens with the trial's scene, then frames."""
    run = proactive("run", TRIALS / "kcg.yaml", "--live", "127.0.0.1:0", "--pace", "0.4", cwd=tmp_path)
    try:
        url = url_from(run.stderr)
        times, deadline = [], time.monotonic() + 60
        while len(set(times)) < 3 and time.monotonic() < deadline and run.poll() is None:
            status, kind, body = _get(url + "state")
            state = json.loads(body)
            assert status == 200 and kind == "application/json"
            assert {"t", "state", "active", "signals", "periods", "frames", "outcome"} <= set(state)
            if state["signals"] is not None:
                times.append(state["t"])
            time.sleep(0.05)
        assert times == sorted(times) and len(set(times)) >= 3, times
        assert state["mode"] == "live" and state["signals"]["t"] == state["t"] and state["active"]
        with urllib.request.urlopen(url + "events", timeout=10) as stream:
            assert stream.headers["Content-Type"] == "text/event-stream"
            assert stream.readline() == b"event: scene\n" and stream.readline().startswith(b"data: ")
            stream.readline()
            batch = json.loads(stream.readline()[len(b"data: "):])
        assert batch["frames"] and len(batch["frames"][0]) == len(FRAME_FIELDS)
        scene = json.loads(_get(url + "scene")[2])
        assert scene["config"]["trial"] == "kcg" and not scene["robot"] and scene["lines"]["F_abort"] > 0
        assert _post(url + "stop", {"X-Proactive-Stop": "1"})[0] == 409  # a simulated trial has no Stop
        out, err = run.communicate(timeout=60)
    finally:
        if run.poll() is None:
            run.kill()
    assert run.returncode == 0, err
    assert out.startswith("kcg: nominal")


def test_stop_needs_a_robot_trial_and_the_page_header():
    """POST /stop interrupts once (on_stop), only for a robot trial, only with the page's header."""
    calls = []
    with LiveView(on_stop=lambda: calls.append(1)) as view:
        view.attach(_kcg(), robot=True)
        scene = json.loads(_get(view.url + "scene")[2])
        assert scene["robot"] and "not a safety function" in scene["safety_note"]
        assert _post(view.url + "stop")[0] == 403
        assert not view.stop_requested.is_set() and calls == []
        assert _post(view.url + "stop", {"X-Proactive-Stop": "1"}) == (200, {"stopping": True})
        assert _post(view.url + "stop", {"X-Proactive-Stop": "1"})[0] == 200
        assert view.stop_requested.is_set() and calls == [1]


def test_the_page_loads_nothing_from_elsewhere():
    """No address but its own server's in the page: every path it loads is relative."""
    for name in ("index.html", "page.js", "page.css"):
        text = (PAGE / name).read_text()
        assert not re.search(r"https?://|(src|href)=[\"']//|@import|url\(", text, re.I), name
    with LiveView() as view:
        for route, name in (("", "index.html"), ("page.js", "page.js"), ("page.css", "page.css")):
            status, kind, body = _get(view.url + route)
            assert status == 200 and body == (PAGE / name).read_bytes()


def test_addresses():
    assert parse_address("8080") == ("127.0.0.1", 8080)
    assert parse_address("127.0.0.3:0") == ("127.0.0.3", 0)
    assert parse_address("[::1]:9000") == ("::1", 9000)
    for bad in ("", "x", "host:", ":80", "127.0.0.1:70000", "127.0.0.1:-1"):
        with pytest.raises(LiveError, match="--live"):
            parse_address(bad)
    with pytest.raises(LiveError, match="not a loopback address.*--allow-remote"):
        LiveView("10.11.12.13", 0)  # refused before any socket is made
    with LiveView("127.0.0.2", 0) as view:
        assert view.url.startswith("http://127.0.0.2:") and view.port > 0


# ---- a recording ----
def test_a_recording_as_the_page_source(tmp_path):
    result = run_trial(_kcg())
    from proactive_hri.runtime.recording.metadata import trial_record

    path = result.recorder.write(tmp_path / "kcg.mcap", *trial_record(result))
    recording = read_recording(path)
    source = RecordingSource(recording)
    t = [f[0] for f in source.frames]
    assert t[0] == 0.0 and t[-1] == pytest.approx(result.end.t) and t[1] == pytest.approx(1 / FRAME_RATE)
    assert [s for _, s in source.changes] == [m["state"] for m in recording.messages("/hlc/state")]
    assert source.outcome["outcome"] == "nominal"
    assert source.snapshot()["state"] == "nominal"


def test_a_recordings_chart_is_drawn_from_the_texts_it_holds(tmp_path):
    """The chart files gone from disk (or changed), the scene compiles the chart from the recording's copies."""
    import shutil

    from proactive_hri.runtime.live.scene import scene_of_recording
    from proactive_hri.runtime.recording.metadata import trial_record

    charts = tmp_path / "charts"
    charts.mkdir()
    for name in ("kcg.yaml", "common.yaml"):
        shutil.copy(ROOT / "behaviours" / name, charts / name)
    trial = tmp_path / "trial.yaml"
    trial.write_text((TRIALS / "kcg.yaml").read_text().replace("behaviour: kcg", "behaviour: charts/kcg.yaml"))
    result = run_trial(load_trial_config(trial))
    path = result.recorder.write(tmp_path / "kcg.mcap", *trial_record(result))
    on_disk = scene_of_recording(read_recording(path))
    (charts / "kcg.yaml").write_text((charts / "kcg.yaml").read_text().replace("carry", "haul"))
    (charts / "common.yaml").unlink()
    kept = scene_of_recording(read_recording(path))
    assert kept["states"] == on_disk["states"] and "carry" in kept["states"]
    assert kept["edges"] == on_disk["edges"] and kept["svg_missing"] == on_disk["svg_missing"]
    assert kept["config"]["trial"] == "kcg" and kept["mode"] == "recording"


# ---- the command line ----
@pytest.mark.parametrize("args, line", [
    (["run", "{kcg}", "--live", "nonsense"], "proactive run: --live: expects [HOST:]PORT with a port from 0 to 65535, got 'nonsense'"),
    (["run", "{kcg}", "--live", "10.11.12.13:0"], "proactive run: --live: 10.11.12.13 is not a loopback address"),
    (["run", "{kcg}", "--pace", "2"], "proactive run: --pace: needs --live"),
    (["run", "{kcg}", "--allow-remote"], "proactive run: --allow-remote: needs --live"),
    (["run", "{kcg}", "--live", "0", "--pace", "fast"], "proactive run: --pace: expects a number from 0"),
    (["run", "{kcg}", "--live", "0", "--pace", "-1"], "proactive run: --pace: expects a number from 0"),
    (["run", "{bad_population}", "--live", "0"], "proactive run: "),
    (["view", "missing.mcap", "--port", "0"], "proactive view: missing.mcap: cannot read it"),
    (["view", "{kcg}", "--port", "0"], "proactive view: {kcg}: this is a trial config, not a recording (view takes a recording (.mcap)"),
    (["view", "x.mcap", "--port", "http"], "proactive view: --port: expects a port from 0 to 65535, got 'http'"),
])
def test_bad_input_is_one_line(args, line, tmp_path):
    kcg = str(TRIALS / "kcg.yaml")
    bad = tmp_path / "bad_population.yaml"
    bad.write_text((TRIALS / "soft_vs_soft_diff.yaml").read_text().replace("population: population", "population: nobody"))
    args = [a.replace("{kcg}", kcg).replace("{bad_population}", str(bad)) for a in args]
    run = proactive(*args, cwd=tmp_path)
    out, err = run.communicate(timeout=60)
    assert run.returncode == 2, (out, err)
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert err.startswith(line.replace("{kcg}", kcg)), err


def test_bench_live_gives_every_figure(tmp_path):
    """`proactive bench --live --repeat 1`: each mode's real-time factor and the publisher's cost."""
    run = proactive("bench", "--live", "--repeat", "1", "--json", cwd=tmp_path)
    out, err = run.communicate(timeout=300)
    assert run.returncode == 0, err
    figures = json.loads(out)
    for mode in ("unrecorded", "recorded", "live, no client", "live, a client that never reads", "live, a client reading"):
        assert figures[f"live real-time factor, {mode}"] > 0, mode
    assert 0 < figures["live publisher, us per period"] < figures["live publisher's call, us"]


def test_one_view_serves_a_session_of_trials():
    """`LiveView` started once, `attach` per trial: an open stream gets each trial's scene, then that
    trial's frames from its start and its outcome (what a robot session gives every trial)."""
    config = _kcg()
    with LiveView() as view:
        with urllib.request.urlopen(view.url + "events", timeout=30) as stream:
            def events(until):
                got = []
                while True:
                    line = stream.readline()
                    if line.startswith(b"data: "):
                        got.append(json.loads(line[6:]))
                        if until(got[-1]):
                            return got

            for trial in (1, 2):
                publisher = view.attach(config, pace=0.0)
                events(lambda e: e.get("generation") == trial)  # (first, on connecting, the empty view's)
                result = run_trial(config, observer=publisher)
                publisher.finish(result.summary())
                batches = events(lambda e: e.get("outcome") is not None)
                frames = [f for b in batches for f in b.get("frames", [])]
                assert frames[0][0] == 0.0 and frames[-1][0] == pytest.approx(result.end.t)
                assert batches[-1]["outcome"]["outcome"] == "nominal"
