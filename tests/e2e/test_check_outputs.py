"""`proactive check DIR` on a work folder: proactive's own outputs are named and skipped, the configs
among them (a verify counterexample, an intent dataset's trials) checked, hidden folders left alone."""

import shutil

import numpy as np

from proactive_hri.runtime.check import OWN_OUTPUTS
from proactive_hri.runtime.cli.main import main
from proactive_hri.runtime.intent.dataset import COLUMNS, Dataset
from proactive_hri.runtime.paths import specs_dir

SMALL_STUDY = specs_dir().parent / "tests" / "study" / "small.yaml"


def check(capsys, *paths):
    code = main(["check", *map(str, paths)])
    out, err = capsys.readouterr()
    return code, out, err


def test_a_work_folder_checks_clean(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["study", str(SMALL_STUDY), "--out", "out/small", "--workers", "1", "--quiet", "--json"]) == 0
    Dataset(np.zeros((2, len(COLUMNS))), [], [[0.5, 0.0]]).save(tmp_path / "out" / "dataset")
    (tmp_path / "counterexamples").mkdir()
    shutil.copy(specs_dir() / "trials" / "kcg.yaml", tmp_path / "counterexamples" / "kcg-prop.yaml")
    (tmp_path / ".proactive").mkdir()
    (tmp_path / ".proactive" / "junk.yaml").write_text("[not: closed\n")  # a hidden folder: not walked
    capsys.readouterr()

    code, out, err = check(capsys, ".")
    assert code == 0 and out == "", out
    for name in OWN_OUTPUTS:
        assert f"{name}: " in err and "written by proactive" in err, err
    assert "counterexamples/kcg-prop.yaml: trial: ok" in err, err
    assert "junk" not in err
    assert "checked 1 file: 0 errors" in err and "(3 of proactive's own outputs skipped)" in err, err


def test_a_config_named_like_an_output_is_still_checked(tmp_path, capsys):
    for name in OWN_OUTPUTS:
        (tmp_path / name).write_text('{"study": "x", "roles": 3}')
    code, out, err = check(capsys, tmp_path)
    assert code == 2 and out.count("roles") == len(OWN_OUTPUTS), out
    assert "skipped" not in err
