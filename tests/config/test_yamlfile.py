"""Reading the project's YAML files: bare names, and errors that name the file."""

from __future__ import annotations

from pathlib import Path

import pytest

from rollwing_ros.config.yamlfile import read_mapping, resolve


class Bad(ValueError):
    pass


def test_a_bare_name_is_a_file_in_the_directory(tmp_path: Path) -> None:
    assert resolve("experimental_rig", tmp_path) == tmp_path / "experimental_rig.yaml"
    assert resolve("x.yaml", tmp_path) == Path("x.yaml")
    assert resolve("sub/x", tmp_path) == Path("sub/x")


@pytest.mark.parametrize(
    "text,match", [("- 1\n- 2\n", "mapping at the top level"), ("a: [1\n", "not valid YAML")]
)
def test_bad_files_name_the_file(tmp_path: Path, text: str, match: str) -> None:
    p = tmp_path / "f.yaml"
    p.write_text(text)
    with pytest.raises(Bad, match=match) as err:
        read_mapping(p, Bad)
    assert str(p) in str(err.value)


def test_a_missing_file_is_an_error_not_a_traceback(tmp_path: Path) -> None:
    with pytest.raises(Bad, match="cannot read"):
        read_mapping(tmp_path / "nope.yaml", Bad)
    assert read_mapping(_write(tmp_path, "a: 1\n"), Bad) == {"a": 1}


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "ok.yaml"
    p.write_text(text)
    return p
