"""An interrupt during any writing command loses nothing (in-process, deterministic).

For ``fit --out``, ``report --out [--figures]``, ``predict --csv`` and
``demo --out``: a KeyboardInterrupt raised mid-way (inside the optimizer,
the figure builder, between two files) and inside the atomic writer itself
(``os.fsync``, ``os.replace``) must give exit 130, one line on stderr naming
what was kept, the previous outputs byte for byte, and no ``.*.tmp`` file.
An interrupt after a single-file command has written keeps the new file
(no work lost) and says so; the multi-file commands (report with figures,
demo) change all their files or none.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from hostile_tally import record

from crashlpm.cli.main import main

OLD = b"previous output \x00\xff kept byte for byte\n"
FIT = {"model": "kelvin-linear", "parameters": {"k": 4.0e5, "c": 2.0e4}, "mass_kg": 1500.0,
       "speed_kmh": 56.0}
FIT_ARGS = ["--model", "kelvin-linear", "--channel", "1", "--settings", "maxiter=3", "--quiet"]


def interrupt(*_a, **_k):
    raise KeyboardInterrupt


def _synced_path(fd: int) -> Path | None:
    try:
        return Path(os.readlink(f"/proc/self/fd/{fd}"))
    except OSError:
        return None


def on_sync(folder: Path, *, after: int = 0):
    """``os.fsync`` that raises KeyboardInterrupt when it syncs a file directly in
    ``folder`` (an output being written there) and ``after`` such files were synced
    before: the interrupt lands on an output named by where it goes, however many
    other files (or folders) the command syncs."""
    real, seen = os.fsync, {"n": 0}
    folder = folder.resolve()   # as /proc names it

    def fsync(fd):
        path = _synced_path(fd)
        if path is not None and path.parent == folder and not path.is_dir():
            if seen["n"] == after:
                raise KeyboardInterrupt
            seen["n"] += 1
        return real(fd)

    return fsync


def on_replace_into(place: Path):
    """``os.replace`` that raises KeyboardInterrupt on the first rename onto ``place``
    (a file) or onto a file anywhere under ``place`` (a folder)."""
    real = os.replace

    def replace(src, dst, **kw):
        d = Path(dst)
        if d == place or place in d.parents:
            raise KeyboardInterrupt
        return real(src, dst, **kw)

    return replace


def patch(monkeypatch, place: Path, spec) -> None:
    """Interrupt at ``spec``: a dotted name (raise on its first call), ``("fsync", after)``
    (see :func:`on_sync`) or ``"replace"`` (see :func:`on_replace_into`), with outputs
    going to ``place``."""
    if spec == "replace":
        monkeypatch.setattr(os, "replace", on_replace_into(place))
    elif isinstance(spec, tuple):
        if not Path("/proc/self/fd").is_dir():
            pytest.skip("the fsync cases name the synced file by /proc/self/fd")
        monkeypatch.setattr(os, "fsync", on_sync(place, after=spec[1]))
    else:
        setattr_dotted(monkeypatch, spec, interrupt)


def setattr_dotted(monkeypatch, dotted: str, value) -> None:
    """``monkeypatch.setattr`` of a dotted name, the module imported by its own name
    (``crashlpm.predict`` is a function, so the name cannot be walked attribute by
    attribute from ``crashlpm``)."""
    import importlib

    parts = dotted.split(".")
    for i in range(len(parts) - 1, 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for name in parts[i:-1]:
            obj = getattr(obj, name)
        monkeypatch.setattr(obj, parts[-1], value)
        return
    raise ImportError(dotted)


def tmp_files(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob(".*.tmp"))


def run(capsys, *argv) -> tuple[int, str]:
    rc = main([str(a) for a in argv])
    err = capsys.readouterr().err
    return rc, err


def check(rc: int, err: str, command: str, expect: str, outputs: dict[Path, bytes | None],
          folder: Path) -> None:
    assert rc == 130
    assert err.count("\n") == 1 and err.startswith(f"crashlpm {command}: interrupted; "), err
    assert expect in err, err
    for path, old in outputs.items():
        if old is None:
            assert not path.exists(), path
        else:
            assert path.read_bytes() == old, path
    assert tmp_files(folder) == []
    record("interrupts", command, "interrupted before its output was complete",
           "exit 130, previous output identical, no temporary file")


@pytest.fixture
def fast_fit(quick_demo_fit, monkeypatch):
    """The demo's calibration made cheap (tests/conftest.py), and its report's figures
    drawn but not turned into SVG (a placeholder in the page): these tests are about
    which files are written, and the rest of the pipeline is unchanged."""
    monkeypatch.setattr("crashlpm.report.fit_report._svg", lambda fig: "<svg></svg>")


# -- fit ------------------------------------------------------------------------------------
#: where the interrupt lands: a function every calibration evaluates its costs through,
#: the writer called with the finished fit, the sync and the rename of the fit file
IN_THE_SEARCH = "crashlpm.models.base.Model.objective"
WHERE_FIT = {
    "optimizer": IN_THE_SEARCH,
    "before writing": "crashlpm.io.write_json_atomic",      # after the search
    "fsync": ("fsync", 0),
    "replace": "replace",
}


@pytest.mark.parametrize("where", sorted(WHERE_FIT))
@pytest.mark.parametrize("existed", [True, False])
def test_fit_interrupted_keeps_the_previous_fit_file(tmp_path, capsys, monkeypatch, where,
                                                     existed):
    out = tmp_path / "FIT.json"
    if existed:
        out.write_bytes(OLD)
    patch(monkeypatch, out if WHERE_FIT[where] == "replace" else tmp_path,
          WHERE_FIT[where])
    rc, err = run(capsys, "fit", "embedded:demo", *FIT_ARGS, "--out", out)
    expect = f"{out} kept as it was" if existed else "nothing was written"
    check(rc, err, "fit", expect, {out: OLD if existed else None}, tmp_path)


def test_fit_interrupted_after_writing_keeps_the_new_fit_and_says_so(tmp_path, capsys,
                                                                      monkeypatch):
    out = tmp_path / "FIT.json"
    out.write_bytes(OLD)
    monkeypatch.setattr("crashlpm.cli.fit_summary.format_table", interrupt)  # the summary
    rc, err = run(capsys, "fit", "embedded:demo", *FIT_ARGS, "--out", out)
    *warnings, last = err.strip().splitlines()
    assert rc == 130 and last == (f"crashlpm fit: interrupted; {out} was written "
                                  "before the interrupt")
    assert all(w.startswith("crashlpm fit: warning:") for w in warnings)   # the fit's own
    assert json.loads(out.read_text())["model"] == "kelvin-linear"   # the finished work
    assert tmp_files(tmp_path) == []
    record("interrupts", "fit", "interrupted after writing", "exit 130, new output kept, named")


# -- predict --csv --------------------------------------------------------------------------
WHERE_PREDICT = {
    "engine": "crashlpm.models.base.Model.simulate_batch",
    "table": "crashlpm.predict.table.csv_text",
    "fsync": ("fsync", 0),
    "replace": "replace",
}


@pytest.mark.parametrize("where", sorted(WHERE_PREDICT))
def test_predict_csv_interrupted_keeps_the_previous_table(tmp_path, capsys, monkeypatch,
                                                          where):
    fit = tmp_path / "fit.json"
    fit.write_text(json.dumps(FIT), encoding="utf-8")
    csv = tmp_path / "table.csv"
    csv.write_bytes(OLD)
    patch(monkeypatch, tmp_path, WHERE_PREDICT[where])
    rc, err = run(capsys, "predict", fit, "--speeds-kmh", "40,56", "--csv", csv)
    check(rc, err, "predict", f"{csv} kept as it was", {csv: OLD}, tmp_path)


# -- report ---------------------------------------------------------------------------------
WHERE_REPORT = {
    "figure builder": "crashlpm.report.figures.sweep_figure",
    "html fsync": ("fsync", 0),
    "figure fsync": ("fsync", 1),           # the html and one figure already staged
    "commit replace": "replace",
    "after staging": "crashlpm.report.fit_report.FitReport.close",
}


@pytest.mark.parametrize("where", sorted(WHERE_REPORT))
def test_report_with_figures_changes_all_its_files_or_none(tmp_path, capsys, monkeypatch,
                                                          where):
    fit = tmp_path / "fit.json"
    fit.write_text(json.dumps(FIT), encoding="utf-8")
    html = tmp_path / "report.html"
    html.write_bytes(OLD)
    figs = tmp_path / "figs"
    figs.mkdir()
    old_fig = figs / "kinematics.png"
    old_fig.write_bytes(OLD + b"png")
    place = figs if where == "figure fsync" else tmp_path
    patch(monkeypatch, place, WHERE_REPORT[where])
    rc, err = run(capsys, "report", fit, "--out", html, "--figures", figs)
    check(rc, err, "report", f"{html} kept as it was", {html: OLD, old_fig: OLD + b"png"},
          tmp_path)
    assert sorted(p.name for p in figs.iterdir()) == ["kinematics.png"]   # none added
    assert f"nothing in {figs} was changed" in err


# -- demo --out DIR -------------------------------------------------------------------------
WHERE_DEMO = {
    "calibration": IN_THE_SEARCH,
    "report builder": "crashlpm.report.fit_report.build_fit_report",
    "between files": "crashlpm.predict.table.csv_text",   # two files staged
    "fsync": ("fsync", 1),                                # one file staged
    "replace": "replace",
}
DEMO_FILES = ("metrics.json", "fit.json", "prediction.csv", "report.html")


@pytest.mark.parametrize("where", sorted(WHERE_DEMO))
def test_demo_interrupted_leaves_the_previous_folder_as_it_was(tmp_path, capsys, monkeypatch,
                                                               fast_fit, where):
    out = tmp_path / "demo"
    out.mkdir()
    olds = {out / f: OLD + f.encode() for f in DEMO_FILES}
    for p, b in olds.items():
        p.write_bytes(b)
    patch(monkeypatch, out, WHERE_DEMO[where])
    rc, err = run(capsys, "demo", "--out", out)
    check(rc, err, "demo", f"nothing in {out} was changed", olds, tmp_path)


def test_demo_interrupted_into_a_new_folder_leaves_no_folder(tmp_path, capsys, monkeypatch,
                                                             fast_fit):
    out = tmp_path / "new" / "demo"
    setattr_dotted(monkeypatch, "crashlpm.predict.table.csv_text", interrupt)
    rc, err = run(capsys, "demo", "--out", out)
    check(rc, err, "demo", "nothing was written", {out: None}, tmp_path)
    assert not (tmp_path / "new").exists()   # the folders it made for its files are gone


def test_a_bad_input_error_mid_way_leaves_nothing_half_written(tmp_path, capsys, monkeypatch,
                                                               fast_fit):
    """Not an interrupt: an error after two of the demo's files were staged."""
    from crashlpm.errors import InputError

    out = tmp_path / "demo"
    out.mkdir()
    (out / "fit.json").write_bytes(OLD)

    def bad(*_a, **_k):
        raise InputError("bad table")

    setattr_dotted(monkeypatch, "crashlpm.predict.table.csv_text", bad)
    rc, err = run(capsys, "demo", "--out", out)
    assert rc == 2 and "bad table" in err
    assert (out / "fit.json").read_bytes() == OLD and sorted(os.listdir(out)) == ["fit.json"]
    record("interrupts", "demo", "error half-way", "exit 2, previous output identical")


def test_atomic_writer_alone_cleans_up_after_an_interrupt(tmp_path, monkeypatch):
    """The API writer, outside any command: the interrupt propagates, the file stays."""
    from crashlpm.io import write_text_atomic

    target = tmp_path / "a.txt"
    target.write_bytes(OLD)
    for name in ("fsync", "replace"):
        monkeypatch.setattr(os, name, interrupt)
        with pytest.raises(KeyboardInterrupt):
            write_text_atomic(target, "new")
        monkeypatch.undo()
        assert target.read_bytes() == OLD and tmp_files(tmp_path) == []
        record("interrupts", "write_text_atomic (API)", "interrupted",
               "KeyboardInterrupt, file identical, no temporary file")
    write_text_atomic(target, "new")
    assert target.read_text() == "new" and oct(target.stat().st_mode & 0o777) != "0o600"
