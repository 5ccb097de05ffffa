"""`proactive export` of a study folder keeps every verified row's every value, whatever it holds."""

import csv
import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from proactive_hri.runtime.cli import main
from proactive_hri.runtime.cli.export import flat_row
from proactive_hri.runtime.study.log import seal

SCALARS = st.one_of(st.none(), st.booleans(), st.integers(-2**53, 2**53), st.text(max_size=20),
                    st.floats(allow_nan=False, allow_infinity=False))
ROWS = st.lists(st.fixed_dictionaries({
    "reason": st.text(max_size=30),  # quotes, commas, line breaks, any script
    "duration_s": st.floats(0, 100),
    "dwell_s": st.dictionaries(st.sampled_from(["agreement", "disagreement", "perception"]), st.floats(0, 9)),
    "human_events": st.lists(st.tuples(st.floats(-1, 9), st.text(max_size=8)), max_size=3),
    "extra": SCALARS,
}), min_size=1, max_size=6)


@settings(max_examples=20)
@given(rows=ROWS)
def test_every_value_of_every_row_is_exported(tmp_path_factory, rows):
    import pyarrow.parquet as pq

    folder = tmp_path_factory.mktemp("study")
    sealed = [seal({"id": f"00-{i:03d}", **row}) for i, row in enumerate(rows)]
    (folder / "results.jsonl").write_text("".join(json.dumps(r) + "\n" for r in sealed))
    assert main.main(["export", str(folder), "--format", "parquet"]) == 0
    assert main.main(["export", str(folder), "--format", "csv"]) == 0
    flat = [flat_row(r) for r in sealed]
    names = list(dict.fromkeys(n for r in flat for n in r))
    table = pq.read_table(folder / "results.parquet")
    assert table.column_names == names and table.num_rows == len(rows)
    for name in names:
        got, want = table.column(name).to_pylist(), [r.get(name) for r in flat]
        assert got == want or got == [None if v is None else str(v) for v in want], name  # a mixed column: text
    with (folder / "results.csv").open(newline="") as f:
        header, *lines = list(csv.reader(f))
    assert header == names and len(lines) == len(rows)
    for line, row in zip(lines, flat):
        for name, text in zip(names, line):
            value = row.get(name)
            assert text == ("" if value is None else repr(value) if isinstance(value, float) else str(value))


def test_the_output_may_not_be_the_log(tmp_path, capsys):
    (tmp_path / "results.jsonl").write_text(json.dumps(seal({"id": "00-000"})) + "\n")
    assert main.main(["export", str(tmp_path), "--format", "csv", "-o", str(tmp_path / "results.jsonl")]) == 2
    assert "is SOURCE" in capsys.readouterr().err
    assert json.loads((tmp_path / "results.jsonl").read_text())["id"] == "00-000"


@pytest.mark.parametrize("what", ["folder", "file"])
def test_neither_a_study_nor_a_recording_is_one_line(tmp_path, capsys, what):
    source = tmp_path / "x"
    source.mkdir() if what == "folder" else source.write_text("hello")
    assert main.main(["export", str(source)]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and ("not a study folder" in err or "neither a study folder" in err)
