"""Collect -> train -> evaluate on a small protocol; determinism; the CLI; the trial integration."""

import json
import numpy as np
import pytest

from proactive_hri.runtime.cli.main import main
from proactive_hri.runtime.intent import DEFAULT_MODEL, LdaRecognizer
from proactive_hri.runtime.study.collect import collect
from proactive_hri.runtime.intent.dataset import COLUMN_NAMES, Dataset, DatasetError
from proactive_hri.runtime.intent.train import train

from .conftest import PROTOCOL


def test_dataset_has_schema_config_trials_and_annotation(small_dataset, tmp_path):
    ds = small_dataset
    assert ds.samples.shape[1] == len(COLUMN_NAMES)
    assert [t["split"] for t in ds.trials].count("train") == 3
    assert [t["split"] for t in ds.trials].count("test") == 3
    assert [t["split"] for t in ds.trials].count("active") == 9
    assert ds.protocol["protocol"] == "test_scripted" and ds.collection["idle_force"] == 1.5
    passive = [t for t in ds.trials if t["split"] != "active"]
    assert all(t["max_abs_Fact_N"] == 0.0 for t in passive)  # the robot was passive
    assert any(t["max_abs_Fact_N"] > 1.0 for t in ds.trials if t["split"] == "active")
    for t in ds.trials:
        start, stop = t["rows"]
        action = ds.column("action")[start:stop]
        if t["action"] is not None:
            assert action[t["action"]["first"]] == 1 and action[: t["action"]["first"]].sum() == 0
    # round trip through the directory
    ds.save(tmp_path / "copy")
    again = Dataset.load(tmp_path / "copy")
    np.testing.assert_array_equal(again.samples, ds.samples)
    assert again.trials == ds.trials


def test_saved_trial_configs_rerun_alone(small_dataset_dir):
    from proactive_hri.runtime.trial import run_trial

    meta = json.loads((small_dataset_dir / "dataset.json").read_text())
    assert (small_dataset_dir / "protocol.yaml").is_file()
    for trial in (meta["trials"][0], meta["trials"][-1]):
        result = run_trial(small_dataset_dir / trial["config"])
        assert result.outcome == trial["outcome"] and round(result.duration_s, 4) == trial["duration_s"]


def test_same_seed_same_model_different_seed_different_model(small_model, tmp_path):
    again = train(collect(PROTOCOL, tmp_path / "again"))
    assert again.to_json() == small_model.to_json()
    text = PROTOCOL.read_text().replace("seed: 7", "seed: 8")
    other = tmp_path / "other.yaml"
    other.write_text(text.replace("../../specs", str(PROTOCOL.parent.parent.parent / "specs")))
    assert train(collect(other, tmp_path / "other")).to_json() != small_model.to_json()


def test_scores_cover_every_split(small_model):
    s = small_model.scores
    for split in ("train", "test", "active", "active_same_goal", "active_other_goal"):
        assert split in s
        assert np.sum(s[split]["confusion"]) == s[split]["samples"]
    assert s["train"]["accuracy"] == 1.0
    assert s["settings"]["paper_test_accuracy"] == 0.9347


def test_cli_collect_train_evaluate_json_and_plot(tmp_path, capsys):
    data, model, plot = tmp_path / "d", tmp_path / "m.json", tmp_path / "lda.png"
    assert main(["intent", "collect", str(PROTOCOL), "--out", str(data), "--quiet"]) == 0
    assert main(["intent", "train", "--data", str(data), "--out", str(model)]) == 0
    capsys.readouterr()
    assert main(["intent", "evaluate", "--data", str(data), "--model", str(model), "--json", "--plot", str(plot)]) == 0
    scores = json.loads(capsys.readouterr().out)
    assert scores["test"]["trials"] == 3 and plot.stat().st_size > 10_000
    assert main(["intent", "evaluate", "--data", str(data), "--model", str(model), "--plot", ""]) == 0
    assert "93.47" in capsys.readouterr().out


def test_cli_bad_input_is_one_line_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    assert main(["intent", "evaluate", "--model", str(bad), "--data", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "corrupt" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert main(["intent", "train", "--data", str(tmp_path / "nothing")]) == 2
    assert "no intent dataset" in capsys.readouterr().err


def test_corrupt_dataset_fails_clearly(small_dataset, tmp_path):
    small_dataset.save(tmp_path / "d")
    (tmp_path / "d" / "samples.npz").write_bytes(b"garbage")
    with pytest.raises(DatasetError, match="samples"):
        Dataset.load(tmp_path / "d")


def test_trials_run_with_the_shipped_lda_model():
    from proactive_hri.runtime.config import load_trial_config
    from proactive_hri.runtime.paths import specs_dir
    from proactive_hri.runtime.trial import build, run_trial

    config = load_trial_config(specs_dir() / "trials" / "kcg.yaml")
    loop = build(config)[-1]
    assert isinstance(loop.recognizer, LdaRecognizer)
    result = run_trial(config)
    intent = result.recorder.column("intent")
    assert (intent == 1).sum() > 0.5 * (intent >= 0).sum()  # the partner pushes to g2 with the robot


@pytest.mark.slow
def test_the_shipped_default_model_is_what_regenerate_makes(tmp_path, capsys):
    """Fails when the simulation (e.g. the human model) changed: run `proactive intent regenerate`."""
    code = main(["intent", "regenerate", "--check", "--data", str(tmp_path / "d")])
    assert code == 0, capsys.readouterr().out
    assert DEFAULT_MODEL.is_file()
