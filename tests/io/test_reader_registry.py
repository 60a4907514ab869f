"""A test format is one registered Format: read_test and detect_format ask the registry."""

from __future__ import annotations

import pytest

from crashlpm.errors import FormatError
from crashlpm.io import reader
from crashlpm.io.reader import Format, detect_format, read_test
from crashlpm.io.test import CrashTest


@pytest.fixture
def registry(monkeypatch):
    """The registry, restored after the test."""
    monkeypatch.setattr(reader, "READERS", dict(reader.READERS))
    monkeypatch.setattr(reader, "FORMATS", dict(reader.FORMATS))
    return reader


def test_the_built_in_formats_are_registered():
    assert {"ev5", "iso-mme", "csv"} <= set(reader.READERS)
    assert reader.FORMATS["nhtsa"] == "ev5" and reader.FORMATS["mme"] == "iso-mme"


def test_one_registration_makes_a_format_readable(registry, tmp_path):
    seen = []

    def read(path, **options):
        seen.append((str(path), options))
        return read_test(tmp_path / "pulse.csv", unit="g")

    (tmp_path / "pulse.csv").write_text("time,a\n0.0,-1.0\n0.001,-2.0\n0.002,-1.0\n")
    rig = tmp_path / "v00001rig.001"
    rig.write_text("0.0\t1.0\n")
    registry.register(Format("rig", read, "a rig export (vNNNNNrig.CCC)", aliases=("r",),
                             matches=lambda p: p.name[6:9] == "rig"))
    assert detect_format(rig) == "rig"
    test = read_test(rig)
    assert isinstance(test, CrashTest) and seen == [(str(rig), {})]
    assert read_test(rig, fmt="r").channel(1).n == 3
    with pytest.raises(FormatError, match="a rig export"):      # named among the understood
        read_test(tmp_path / "missing")
