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


def _console_commands() -> list[list[list[str]]]:
    """The ``$ crashlpm ...`` lines of each ``console`` block of the README, as argv."""
    import re

    blocks = re.findall(r"```console\n(.*?)```", (REPO / "README.md").read_text(), re.S)
    return [[shlex.split(ln[2:], comments=True)[1:] for ln in b.splitlines()
             if ln.startswith("$ crashlpm ")] for b in blocks]


def test_every_readme_fit_line_builds_its_model():
    """A fit line's options are ones its model takes (on the real data too, where the
    command itself cannot run here)."""
    from crashlpm.cli.fit import model_from_args
    from crashlpm.cli.main import build_parser

    lines = [argv for block in _console_commands() for argv in block if argv[0] == "fit"]
    assert len(lines) >= 3
    for argv in lines:
        model_from_args(build_parser().parse_args(argv))   # raises on an unknown option


@pytest.mark.slow
def test_the_readme_demo_console_runs_line_by_line(tmp_path, monkeypatch, capsys,
                                                   quick_demo_fit):
    """The first console block, on the embedded test, as a user types it (in an empty
    folder; the batch and catalog lines are the batch tests', which run a manifest
    of the repository): every command exits 0. (Calibrations are shortened.)"""
    block = _console_commands()[0]
    monkeypatch.chdir(tmp_path)
    ran = 0
    for argv in block:
        if argv[0] in ("batch", "catalog"):
            continue
        assert main(argv) == 0, f"crashlpm {shlex.join(argv)}: {capsys.readouterr().err}"
        ran += 1
    assert ran >= 7
    assert (tmp_path / "demo-fit.html").is_file() and (tmp_path / "run64.csv").is_file()
