"""The model file: round trip, the shipped default, and every kind of bad file failing clearly."""

import json

import pytest

from proactive_hri.plant.goals import GoalLayout
from proactive_hri.runtime.intent import DEFAULT_MODEL, IntentModelError, LdaRecognizer, load_model, make_recognizer
from proactive_hri.config.source import SourceError


def test_round_trip_is_exact(small_model, tmp_path):
    path = small_model.save(tmp_path / "m.json")
    again = load_model(path)
    assert again == small_model
    assert again.to_json() == small_model.to_json()


def test_the_file_holds_what_it_promises(small_model):
    data = json.loads(small_model.to_json())
    for key in ("coef", "intercept", "classes", "feature_version", "features", "goals", "idle_force",
                "training", "scores", "projection"):
        assert key in data
    assert len(data["coef"]) == 3 and all(len(r) == 13 for r in data["coef"])
    assert data["training"]["lda"]["estimator"] == "LinearDiscriminantAnalysis"
    assert data["training"]["protocol"]["protocol"] == "test_scripted"
    assert "test" in data["scores"] and "active" in data["scores"]


def test_the_shipped_default_model_loads_for_the_default_layout():
    model = load_model(DEFAULT_MODEL)
    assert model.n_goals == 3 and len(model.coef[0]) == 13
    recognizer = make_recognizer({"idle_force": 1.5}, GoalLayout())
    assert isinstance(recognizer, LdaRecognizer)
    assert model.scores["test"]["accuracy"] >= 0.9347
    assert model.training["protocol"]["partner"]["kind"] == "human"


def _write(tmp_path, data, text=None):
    path = tmp_path / "bad.json"
    path.write_text(text if text is not None else json.dumps(data))
    return path


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d.update(feature_version=99), "feature_version"),
    (lambda d: d.update(format="something-else"), "not an intent model"),
    (lambda d: d["coef"][0].pop(), "coef[0]"),
    (lambda d: d["coef"].pop(), "coef"),
    (lambda d: d.update(intercept=[0.0, "x", 1.0]), "intercept[1]"),
    (lambda d: d.update(classes=[2, 1, 0]), "classes"),
    (lambda d: d.pop("idle_force"), "idle_force"),
    (lambda d: d.update(idle_force=-1), "idle_force"),
    (lambda d: d["goals"].update(positions=[]), "goals.positions"),
])
def test_bad_fields_fail_at_load_naming_the_field(small_model, tmp_path, mutate, message):
    data = small_model.to_dict()
    mutate(data)
    with pytest.raises(IntentModelError, match=message.replace("[", r"\[").replace("]", r"\]")):
        load_model(_write(tmp_path, data))


def test_corrupt_json_and_non_finite_numbers_fail_at_load(small_model, tmp_path):
    text = small_model.to_json()
    with pytest.raises(IntentModelError, match="corrupt"):
        load_model(_write(tmp_path, None, text[: len(text) // 2]))
    with pytest.raises(IntentModelError, match="NaN|non-finite"):
        load_model(_write(tmp_path, None, text.replace(repr(small_model.intercept[0]), "NaN", 1)))
    with pytest.raises(IntentModelError, match="no such"):
        load_model(tmp_path / "missing.json")


def test_model_errors_are_one_line_source_errors_for_the_cli(tmp_path):
    with pytest.raises(SourceError):
        load_model(_write(tmp_path, None, "{"))


def test_a_layout_the_model_was_not_trained_for_fails_at_build_time(small_model):
    with pytest.raises(IntentModelError, match="3 goals.*2"):
        LdaRecognizer(small_model, GoalLayout(angles_deg=(-20.0, 20.0)).positions, 1.5)
    with pytest.raises(IntentModelError, match="g1"):
        LdaRecognizer(small_model, GoalLayout(angles_deg=(-30.0, 0.0, 40.0)).positions, 1.5)


def test_intent_lda_false_selects_the_placeholder_without_a_model():
    from proactive_hri.runtime.intent import ForceDirectionRecognizer

    assert isinstance(make_recognizer({"idle_force": 1.5, "intent_lda": False}, GoalLayout()), ForceDirectionRecognizer)


def test_reproduction_check_tolerates_rounding_and_catches_a_real_change():
    from proactive_hri.runtime.intent.model import REPRODUCTION_RTOL, largest_difference

    shipped = {"coef": [[1.0, -2.5]], "classes": ["idle", "g1"], "n": 3}
    rounded = {"coef": [[1.0 + 1e-15, -2.5]], "classes": ["idle", "g1"], "n": 3}
    assert largest_difference(shipped, shipped) is None
    where, rel = largest_difference(shipped, rounded)
    assert where == "coef[0][0]" and rel <= REPRODUCTION_RTOL
    changed = {"coef": [[1.0, -2.5 * (1 + 1e-6)]], "classes": ["idle", "g1"], "n": 3}
    assert largest_difference(shipped, changed)[0] == "coef[0][1]"
    assert largest_difference(shipped, changed)[1] > REPRODUCTION_RTOL
    assert largest_difference(shipped, {**shipped, "classes": ["idle", "g2"]}) == ("classes[1]", float("inf"))
    assert largest_difference(shipped, {"coef": [[1.0, -2.5]]})[1] == float("inf")
