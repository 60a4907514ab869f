"""The Python examples of README.md and docs/api.md run as written on the embedded test."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import crashlpm

REPO = Path(__file__).resolve().parents[1]


def _python_blocks(path: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", path.read_text(encoding="utf-8"), flags=re.S)


@pytest.fixture
def short_search(monkeypatch):
    """The examples' calibrations with a short search (the pipeline is unchanged)."""
    real = crashlpm.calibrate.calibrate

    def quick(*a, **k):
        return real(*a, **dict(k, settings={"max_generations": 15}))

    monkeypatch.setattr(crashlpm.calibrate, "calibrate", quick)


@pytest.mark.parametrize("doc", ["README.md", "docs/api.md"])
def test_python_examples_run(doc, short_search, tmp_path, monkeypatch, capsys):
    blocks = _python_blocks(REPO / doc)
    assert blocks, f"{doc} has no python example"
    monkeypatch.chdir(tmp_path)
    for code in blocks:
        exec(compile(code, doc, "exec"), {"__name__": "__doc_example__"})
    assert (tmp_path / "demo.json").is_file() and (tmp_path / "demo.html").is_file()
    assert "Fit(model=" in capsys.readouterr().out   # print(fit): the calibrated model
