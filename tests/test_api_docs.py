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
    real = crashlpm.calibrate

    def quick(*a, **k):
        return real(*a, **dict(k, settings={"max_generations": 15}))

    monkeypatch.setattr(crashlpm, "calibrate", quick)


@pytest.mark.parametrize("doc", ["README.md", "docs/api.md"])
def test_python_examples_run(doc, short_search, tmp_path, monkeypatch, capsys):
    blocks = _python_blocks(REPO / doc)
    assert blocks, f"{doc} has no python example"
    monkeypatch.chdir(tmp_path)
    for code in blocks:
        exec(compile(code, doc, "exec"), {"__name__": "__doc_example__"})
    assert (tmp_path / "demo.json").is_file() and (tmp_path / "demo.html").is_file()
    assert "Fit(model=" in capsys.readouterr().out   # print(fit): the calibrated model


def test_the_documented_signature_is_the_functions():
    """docs/api.md's signature of calibrate names every parameter of the function, in
    order, with its default."""
    import inspect

    text = (REPO / "docs" / "api.md").read_text(encoding="utf-8")
    block = re.search(r"```text\n(calibrate\(.*?\) -> Fit)\n```", text, flags=re.S).group(1)
    documented = re.findall(r"(\w+)=([^,|)]+)", block.replace("\n", " "))
    sig = inspect.signature(crashlpm.calibrate)
    given = [(n, p.default) for n, p in sig.parameters.items()
             if p.default is not inspect.Parameter.empty]
    assert [n for n, _ in documented] == [n for n, _ in given]
    for (name, text_default), (_, default) in zip(documented, given):
        assert text_default.strip() == repr(default).replace("'", '"'), name
