"""The README's two commands are the ones CI and users run."""

from __future__ import annotations

import shlex
from pathlib import Path

import pytest

from crashlpm.cli.main import main

REPO = Path(__file__).resolve().parents[1]


def _readme_test_line() -> str:
    lines = (REPO / "README.md").read_text().splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.startswith("<!-- test-command:"))
    assert lines[i + 1].startswith("```")
    return lines[i + 2]


def test_ci_runs_the_readme_test_line():
    line = _readme_test_line()
    assert "pytest" in line
    ci = (REPO / ".ci" / "run").read_text().splitlines()
    assert line in ci  # the same line, as it is


def _readme_demo_line() -> str:
    lines = (REPO / "README.md").read_text().splitlines()
    return next(ln for ln in lines if "crashlpm demo" in ln and "pip install" in ln)


@pytest.mark.slow
def test_readme_demo_command_writes_a_report(tmp_path, monkeypatch, capsys, quick_demo_fit):
    """The crashlpm part of the README's install-and-demo line, run as it is (in an
    empty folder), writes the report the README promises: HTML with its plots. (Its
    calibrations are shortened; the demo's fit itself is checked by
    tests/cli/test_foundation_cli.py.)"""
    line = _readme_demo_line()
    argv = shlex.split(line.split("&&")[-1])
    assert argv[:2] == ["crashlpm", "demo"], line
    out = Path(argv[argv.index("--out") + 1])
    monkeypatch.chdir(tmp_path)
    assert main(argv[1:]) == 0, capsys.readouterr().err
    report = tmp_path / out / "report.html"
    assert f"`{out}/report.html`" in (REPO / "README.md").read_text()   # the file it names
    assert str(out / "report.html") in capsys.readouterr().out
    html = report.read_text(encoding="utf-8")
    assert html.startswith("<!DOCTYPE html>") and html.rstrip().endswith("</html>")
    assert html.count("<svg") >= 4   # the figures, inline


def test_readme_quotes_the_layer_contract_as_it_is():
    import tomllib

    contract = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["importlinter"]
    layers = contract["contracts"][0]["layers"]
    lines = (REPO / "README.md").read_text().splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.startswith("<!-- layers:"))
    quoted = [part.strip().strip("`") for part in lines[i + 1].split("->")]
    assert quoted == list(reversed(layers))
