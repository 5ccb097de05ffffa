"""A file that cannot be read is an error whose location is a field (`file`), its problem another
(`problem`): readers that add their own location read the fields, never the message's prefix."""

from __future__ import annotations

import pytest

from proactive_hri.config.source import SourceError, Where, load_yaml


def test_a_missing_file_names_it_as_a_field(tmp_path):
    path = tmp_path / "nope.yaml"
    with pytest.raises(SourceError) as info:
        load_yaml(path)
    error = info.value
    assert (error.file, error.problem, error.where) == (str(path), "no such file", None)
    assert str(error) == error.message == f"{path}: no such file"


def test_a_folder_is_refused_with_its_path_as_a_field(tmp_path):
    with pytest.raises(SourceError) as info:
        load_yaml(tmp_path)
    assert info.value.file == str(tmp_path) and info.value.problem.startswith("is a folder")


def test_a_located_error_keeps_its_message_and_takes_its_file_from_where():
    error = SourceError("needs a number", Where("a.yaml", 3, 5), key="x")
    assert (error.file, error.problem, str(error)) == ("a.yaml", "needs a number", "a.yaml:3:5: needs a number")
