"""The recording format alone: what is written is what is read, a damaged file is one error line."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from proactive_hri.runtime.recording import PERIODIC, RecordingError, read_recording, write_recording
from proactive_hri.runtime.recording.channels import column_unit

FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=64)
NAMES = [name for c in PERIODIC for name in c.columns if name not in ("intent", "scores", "yaw")]


@st.composite
def recordings(draw):
    n = draw(st.integers(1, 40))
    columns = {name: draw(hnp.arrays(np.float64, n, elements=FLOATS)) for name in NAMES}
    columns["t"] = np.arange(n) / 500.0
    columns["force_t"] = np.maximum.accumulate(draw(hnp.arrays(np.float64, n, elements=st.floats(0, 3600))))
    columns["yaw"] = draw(hnp.arrays(np.float64, n, elements=st.floats(-3.1, 3.1)))
    goals = draw(st.integers(1, 5))
    columns["intent"] = draw(hnp.arrays(np.int64, n, elements=st.integers(-1, goals - 1)))
    columns["scores"] = draw(st.one_of(st.none(), hnp.arrays(np.float64, (n, goals), elements=st.floats(-1e6, 1e6))))
    states = draw(st.lists(st.text(min_size=1, max_size=12), min_size=1, max_size=n))
    sparse = [(i / 500.0, "/hlc/state", {"state": s}) for i, s in enumerate(states)]
    sparse.append((0.001, "/protocol/event", {"source": "robot", "name": "grasp detected", "detail": "ü \"quoted\""}))
    return columns, sparse


def same(a, b) -> bool:
    return (math.isnan(a) and math.isnan(b)) if (isinstance(a, float) and math.isnan(a)) else a == b


@settings(max_examples=30)
@given(recordings())
def test_what_is_written_is_read(tmp_path_factory, drawn):
    columns, sparse = drawn
    path = tmp_path_factory.mktemp("rec") / "r.mcap"
    write_recording(path, columns, sparse, {"config": {"trial": "x"}, "outcome": {"class": "success"}})
    recording = read_recording(path)
    table = recording.table()
    n = len(columns["t"])
    assert all(recording.counts[c.topic] == n for c in PERIODIC)
    assert recording.metadata == {"config": {"trial": "x"}, "outcome": {"class": "success"}}
    for name in NAMES:  # CDR doubles exactly; JSON numbers through repr exactly, non-finite as null -> NaN
        got, want = table[f"{name}_{column_unit(name)}"], columns[name]
        if name.startswith(("Fact", "Fref", "Fstr")):
            want = np.where(np.isfinite(want), want, np.nan)
        assert all(same(a, b) for a, b in zip(got.tolist(), want.tolist())), name
    assert np.allclose(table["force_t_s"], columns["force_t"], rtol=0, atol=1e-9)  # a stamp's ns
    yaw = table["yaw_rad"]  # through the quaternion: the same angle
    assert np.allclose(np.cos(yaw), np.cos(columns["yaw"]), atol=1e-12)
    assert np.allclose(np.sin(yaw), np.sin(columns["yaw"]), atol=1e-12)
    assert table["intent"] == ["none" if i < 0 else f"g{i + 1}" for i in columns["intent"].tolist()]
    if columns["scores"] is not None:
        for g in range(columns["scores"].shape[1]):
            assert table[f"score_g{g + 1}"].tolist() == columns["scores"][:, g].tolist()
    states = [s["state"] for _, topic, s in sparse if topic == "/hlc/state"]  # one a period, held after the last
    assert table["state"] == [states[min(i, len(states) - 1)] for i in range(n)]
    assert recording.messages("/protocol/event")[0]["detail"] == "ü \"quoted\""


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    n = 1500  # two chunks
    columns = {name: np.sin(np.arange(n) * (i + 1)) for i, name in enumerate(NAMES + ["yaw"])}
    columns.update(t=np.arange(n) / 500.0, force_t=np.arange(n) / 500.0, intent=np.zeros(n, np.int64), scores=np.ones((n, 3)))
    path = tmp_path_factory.mktemp("whole") / "w.mcap"
    write_recording(path, columns, [(0.0, "/hlc/state", {"state": "a"})], {"config": {"k": "v"}})
    read_recording(path).table()  # whole, it reads
    return path.read_bytes()


@settings(max_examples=60)
@given(data=st.data())
def test_a_damaged_recording_is_one_error_line(tmp_path_factory, whole, data):
    damaged = bytearray(whole)
    if data.draw(st.booleans(), label="truncate"):
        damaged = damaged[:data.draw(st.integers(0, len(whole) - 1), label="keep")]
    else:
        at = data.draw(st.integers(0, len(whole) - 1), label="byte")
        damaged[at] ^= 1 << data.draw(st.integers(0, 7), label="bit")
    path = tmp_path_factory.mktemp("bad") / "d.mcap"
    path.write_bytes(bytes(damaged))
    with pytest.raises(RecordingError) as caught:
        read_recording(path)
    message = str(caught.value)
    assert "\n" not in message and message.startswith(str(path))


def test_an_mcap_of_other_channels_is_not_a_proactive_recording(tmp_path):
    from mcap.writer import Writer

    path = tmp_path / "other.mcap"
    with path.open("wb") as f:
        writer = Writer(f)
        writer.start()
        schema = writer.register_schema("s", "jsonschema", b"{}")
        channel = writer.register_channel("/x", "json", schema)
        writer.add_message(channel, 1, b"{}", 1)
        writer.finish()
    with pytest.raises(RecordingError, match="not a proactive recording"):
        read_recording(path).table()
