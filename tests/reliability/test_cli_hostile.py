"""The command line under hostile input: exit 2, one line on stderr, no
traceback, and no output file written or changed.

- Test files: the readers' corruptions (``hostile_cases``, every class and
  format) given to ``inspect``, ``metrics`` and ``fit``. What the CLI says
  must be what the reader says: when reading raises a FormatError, stderr is
  exactly ``crashlpm CMD: error: <that error>``. ``fit`` stops at the
  calibration (patched) when its input was accepted, so the suite stays fast.
- Fit and parameter files: hostile JSON (``hostile_cli.json_case``) given to
  ``predict``, ``simulate``, ``report`` and ``modal``.
- Options: unknown options, bad values, unknown model or channel, output
  paths that cannot be written (plain parametrize).
- Subprocesses: a real ``python -m crashlpm.cli.main`` and the ``crashlpm``
  script on a terminal (pty) show one line and no traceback.

A pre-existing output file (``--out``, ``--csv``) is byte-identical after an
error, and no file (temporary or not) appears when there was none.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from hostile_cases import CLASSES, STRATEGIES
from hostile_cli import (
    DEMO,
    FITS,
    JSON_CLASSES,
    OPTIONS,
    PREVIOUS,
    assert_one_line_error,
    json_case,
    materialise,
    run,
    snapshot,
)
from hostile_files import MAX_CRUSH, READERS, T_PULSE, VALID, workspace
from hostile_tally import record
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from crashlpm.calibrate import session
from crashlpm.errors import FormatError
from crashlpm.io import open_test

FIXTURES = settings(suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow, HealthCheck.filter_too_much])


class Calibrating(Exception):
    """``fit`` accepted its input and reached the calibration (patched in)."""


@pytest.fixture
def no_calibration(monkeypatch):
    def stop(*args, **kwargs):
        raise Calibrating
    monkeypatch.setattr(session, "calibrate_pulses", stop)


def _test_argv(command: str, reader: str, entry: Path, out: Path) -> list:
    csv = reader == "csv"
    argv = [command, entry] + (["--unit", "g"] if csv else [])
    if command != "inspect":
        argv += ["--channel", "1"] + (["--speed-kmh", "56"] if csv else [])
    if command == "fit":
        argv += ["--model", "kelvin-linear", "--out", out, "--quiet"]
        argv += ["--mass-kg", "1500"] if csv else []
    return argv


# -- test files ---------------------------------------------------------------------------

@pytest.mark.parametrize("command", ["inspect", "metrics", "fit"])
@FIXTURES
@given(data=st.data())
def test_commands_on_hostile_test_files(capsys, no_calibration, command, data):
    reader = data.draw(st.sampled_from(READERS), label="reader")
    klass = data.draw(st.sampled_from(CLASSES), label="class")
    valid = VALID[reader]
    case = data.draw(STRATEGIES[klass](valid), label="case")
    space = workspace(reader)
    with space.corrupted(case.file, case.data):
        entry, outdir = space.entry, space.out
        out = outdir / "fit.json"
        if data.draw(st.booleans(), label="previous fit file"):
            out.write_bytes(PREVIOUS)
        before = snapshot(outdir)
        try:  # what the reader says, directly
            direct = open_test(entry, unit=valid.unit)
            if command != "inspect":
                direct.channel(1)
        except FormatError as exc:
            direct = exc
        try:
            code, stdout, err = run(capsys, _test_argv(command, reader, entry, out))
        except Calibrating:
            code, stdout, err = "calibrating", "", capsys.readouterr().err
        assert snapshot(outdir) == before
        if isinstance(direct, FormatError):
            assert (code, err) == (2, f"crashlpm {command}: error: {direct}\n")
            assert stdout == ""
            outcome = "exit 2, the reader's FormatError" + (", line" if direct.line else "")
        elif code == 2:
            assert_one_line_error(err, command)
            assert stdout == ""
            outcome = "exit 2, one line (analysis)"
        elif code == 0:  # stderr: at most data-quality warnings and notes
            assert all(line.startswith(("warning: ", "note: ")) for line in err.splitlines())
            assert stdout.strip()
            outcome = "exit 0"
        else:
            assert (code, command) == ("calibrating", "fit"), (code, err)
            outcome = "accepted up to the calibration"
        record("cli", command, klass, outcome)


def test_the_valid_test_files_give_the_closed_form_crush(capsys):
    # the half-sine pulse stops v0 = 56 km/h in T = 20 ms: Cm = v0 T / 2 at tm = T (the
    # ISO-MME header says 15.607 m/s, so its speed is given as 56 km/h)
    for reader in READERS:
        with tempfile.TemporaryDirectory() as tmp:
            entry = VALID[reader].write(Path(tmp))
            argv = _test_argv("metrics", reader, entry, Path(tmp) / "x") + ["--json"]
            code, out, err = run(capsys, argv + (["--speed-kmh", "56"] if reader == "iso-mme"
                                                 else []))
        assert (code, err) == (0, "")
        metrics = json.loads(out)["metrics"]
        assert metrics["max_crush_m"] == pytest.approx(MAX_CRUSH, rel=1e-2)
        assert metrics["time_of_max_crush_s"] == pytest.approx(T_PULSE, rel=3e-2)


# -- fit and parameter files ---------------------------------------------------------------

def _json_argv(command: str, path: Path, out: Path) -> list:
    return {"predict": ["predict", path, "--speeds-kmh", "40,56", "--csv", out],
            "simulate": ["simulate", "--params", path],
            "report": ["report", path, "--out", out],
            "modal": ["modal", "--params", path]}[command]


_JSON_FOLDER = workspace("csv").base / "json"
_JSON_FOLDER.mkdir()


def _json_example(capsys, command: str, data) -> None:
    klass = data.draw(st.sampled_from(JSON_CLASSES), label="class")
    fit = FITS[data.draw(st.sampled_from(sorted(FITS)), label="fit")]
    case = data.draw(json_case(klass, fit), label="case")
    folder = _JSON_FOLDER
    for p in folder.iterdir():
        p.unlink()
    path = folder / "fit.json"
    path.write_bytes(case.data)
    out = folder / ("out.csv" if command == "predict" else "report.html")
    if data.draw(st.booleans(), label="previous output"):
        out.write_bytes(PREVIOUS)
    before = snapshot(folder)
    code, stdout, err = run(capsys, _json_argv(command, path, out))
    if code == 0:
        assert err == "" and stdout.strip(), (case.what, err)
        if command == "predict":
            assert out.read_text().startswith("speed_kmh")
        if command == "report":
            assert out.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")
        outcome = "exit 0"
    else:
        assert snapshot(folder) == before, case.what
        if code == 1:
            assert command == "predict" and "diverged" in stdout, (case.what, stdout)
            outcome = "exit 1 (every run diverged), output kept"
        else:
            assert code == 2, (case.what, code)
            assert_one_line_error(err, command)
            assert stdout == "", case.what
            outcome = "exit 2, one line" + (" naming the file" if str(path) in err else "")
            if str(path) not in err and os.environ.get("CRASHLPM_HOSTILE_SHOW"):
                print(f"\n{command} {klass}: {err.strip()[:300]}", file=sys.__stderr__)
    record("cli", command, klass, outcome)


@pytest.mark.parametrize("command", ["predict", "simulate", "modal"])
@FIXTURES
@given(data=st.data())
def test_commands_on_hostile_fit_files(capsys, command, data):
    _json_example(capsys, command, data)


@pytest.mark.slow
@settings(FIXTURES, max_examples=80)
@given(data=st.data())
def test_report_on_hostile_fit_files(capsys, data):
    # a report that is accepted renders its figures (0.5 s): fewer examples
    _json_example(capsys, "report", data)


# -- options ------------------------------------------------------------------------------

@pytest.mark.parametrize("previous", [True, False], ids=["previous-output", "no-output"])
@pytest.mark.parametrize("argv, says", OPTIONS, ids=[" ".join(a[:1] + a[2:])[:60]
                                                      for a, _ in OPTIONS])
def test_bad_options_exit_2_with_one_line_and_touch_no_output(capsys, tmp_path, argv, says,
                                                              previous):
    out = tmp_path / "out" / "result.out"
    out.parent.mkdir()
    if previous:
        out.write_bytes(PREVIOUS)
    argv_ = materialise(argv, tmp_path, out)
    before = snapshot(tmp_path)
    code, stdout, err = run(capsys, argv_)
    assert code == 2, (argv, err)
    assert_one_line_error(err, argv[0])
    assert says in err and stdout == ""
    assert snapshot(tmp_path) == before
    record("cli", argv[0], "options", "exit 2, one line, output untouched")


def test_predict_keeps_the_old_table_when_every_run_diverges(capsys, tmp_path):
    # a stiffness of 1e300 N/m: every run diverges (exit 1, "the work failed"); the
    # previous --csv table stays as it was
    fit = tmp_path / "fit.json"
    fit.write_text(json.dumps({**FITS["kelvin-linear"], "parameters": {"k": 1e300, "c": 1e300}}))
    out = tmp_path / "table.csv"
    out.write_bytes(PREVIOUS)
    code, stdout, err = run(capsys, ["predict", fit, "--csv", out, "--speeds-kmh", "40,56"])
    assert code == 1 and out.read_bytes() == PREVIOUS
    assert stdout.strip().splitlines()[-1] == f"every run diverged: {out} not written"
    assert "Traceback" not in err
    record("cli", "predict", "huge", "exit 1 (every run diverged), output kept")


@pytest.mark.parametrize("text, says, commands", [
    ('{"model": 5, "parameters": {"k": 1e6, "c": 2e4}, "mass_kg": 1500, "speed_kmh": 56}',
     '"model" must be', ("simulate", "modal")),
    ('{"model": "kelvin-linear", "parameters": {"k": 1e6, "c": 2e4}, "mass_kg": 1500, '
     '"speed_kmh": 56, "model_options": [1]}', '"model_options" must be', ("simulate", "modal")),
    ('{"model": "kelvin-linear", "parameters": {"k": 1e6, "c": 2e4}, "mass_kg": 1500, '
     '"speed_kmh": 56, "model_options": "plastic"}', '"model_options" must be',
     ("simulate", "modal")),
    ('{"model": "kelvin-linear", "parameters": {"k": 1e6, "c": 2e4}, "mass_kg": 1500, '
     '"speed_kmh": 56, "speed2_kmh": "fast"}', '"speed2_kmh" must be', ("simulate",)),
    # these did not name the file the model, the mass or the speed is missing from
    ('{"model": "kelvin_linear", "parameters": {"k": 1e6, "c": 2e4}, "mass_kg": 1500, '
     '"speed_kmh": 56}', "unknown model 'kelvin_linear'", ("simulate", "modal")),
    ('{"model": "kelvin-linear", "parameters": {"k": 1e6, "c": 2e4}, "speed_kmh": 56}',
     "has no mass_kg", ("simulate", "modal")),
    ('{"model": "kelvin-linear", "parameters": {"k": 1e6, "c": 2e4}, "mass_kg": 1500}',
     "has no speed_kmh", ("simulate",)),
    ('{"model": "double-smd", "parameters": {"k1": 1e6, "c1": 2e4, "k2": 1e5, "c2": 1e3}, '
     '"mass_kg": 1500, "speed_kmh": 56}', "has no mass2_kg", ("simulate", "modal")),
    ('{"model": "kelvin-linear", "parameters": {"k": 1e6, "c": 2e4}, "mass_kg": 1500, '
     '"speed_kmh": 56}', "modal analysis is defined for double-smd", ("modal",)),
])
def test_simulate_and_modal_name_the_parameter_file(capsys, tmp_path, text, says, commands):
    # the first four raised AttributeError / TypeError / ValueError (a traceback)
    path = tmp_path / "p.json"
    path.write_text(text)
    for command in commands:
        code, _out, err = run(capsys, [command, "--params", path])
        assert code == 2 and says in err and str(path) in err, err
        assert_one_line_error(err, command)


def test_report_checks_the_fit_file_and_names_it(capsys, tmp_path):
    # a fit file without speed_kmh made 'report' raise KeyError; a negative mass said
    # "mass_kg must be positive, got np.float64(-1500.0)" without the file
    for key, value, says in (
            ("speed_kmh", None, 'missing "speed_kmh" (a fit file has model, parameters, '
             "mass_kg and speed_kmh)"),
            ("mass_kg", -1500, '"mass_kg" must be a positive number, got -1500')):
        fit = dict(FITS["kelvin-linear"])
        if value is None:
            del fit[key]
        else:
            fit[key] = value
        path = tmp_path / "fit.json"
        path.write_text(json.dumps(fit))
        code, _out, err = run(capsys, ["report", path, "--out", tmp_path / "r.html"])
        assert (code, err) == (2, f"crashlpm report: error: {path}: {says}\n")
        assert not (tmp_path / "r.html").exists()


# -- JSON beyond the parser's limits, report-only keys, huge filter classes -------------

_LIMITS = [
    pytest.param(["predict", "@json"], '{"model": "kelvin-linear", "parameters": {"k": 1'
                 + "0" * 5000 + ', "c": 1}, "mass_kg": 1500, "speed_kmh": 56}',
                 id="json-int-beyond-4300-digits"),
    pytest.param(["simulate", "--params", "@json"], "[" * 100000 + "]" * 100000,
                 id="json-nesting"),
    pytest.param(["predict", "@json"], '{"model": "kelvin-linear", "parameters": {"k": 1e6, '
                 '"c": 1}, "mass_kg": 1' + "0" * 400 + ', "speed_kmh": 56}',
                 id="json-int-beyond-float"),
    pytest.param(["report", "@json", "--out", "@out"], json.dumps(
        {**FITS["kelvin-linear"], "provenance": ["not", "a", "mapping"]}),
                 id="report-provenance-list"),
    pytest.param(["report", "@json", "--out", "@out"], json.dumps(
        {**FITS["kelvin-linear"], "history": "abc"}),
                 id="report-history-string"),
    pytest.param(["metrics", DEMO, "--channel", "1", "--filter", "cfc1e308"], None,
                 id="filter-cfc-huge"),
    pytest.param(["metrics", DEMO, "--channel", "1", "--filter", "fir:100000000:500"], None,
                 id="filter-fir-order-huge"),
    pytest.param(["predict", "@json"], '{"model": "kelvin-linear", "parameters": {"k": true, '
                 '"c": 1}, "mass_kg": 1500, "speed_kmh": 56}', id="parameter-true"),
    pytest.param(["simulate", "--params", "@json", "--model", "kelvin-linear", "--mass-kg",
                  "1500", "--speed-kmh", "56"], '{"k": "1e6", "c": 1}', id="parameter-string"),
]


@pytest.mark.parametrize("argv, text", _LIMITS)
def test_inputs_beyond_parser_limits_and_report_only_keys(capsys, tmp_path, argv, text):
    path = tmp_path / "fit.json"
    if text is not None:
        path.write_text(text)
    out = tmp_path / "out.html"
    code, _stdout, err = run(capsys, [{"@json": path, "@out": out}.get(a, a) for a in argv])
    assert code == 2
    assert_one_line_error(err, argv[0])
    assert not out.exists()
    if text is not None:
        assert str(path) in err


# -- real processes ----------------------------------------------------------------------

def _broken_csv(folder: Path) -> Path:
    path = folder / "broken.csv"
    path.write_text("time,sled_x\n0.0000,1.0\n0.0001,nan\n0.0002,2.0\n")
    return path


def test_a_real_process_prints_one_line_and_no_traceback(tmp_path):
    path = _broken_csv(tmp_path)
    env = {**os.environ, "CRASHLPM_DEBUG": ""}
    env.pop("CRASHLPM_DEBUG")
    proc = subprocess.run([sys.executable, "-m", "crashlpm.cli.main", "inspect", str(path),
                           "--unit", "g"], capture_output=True, text=True, env=env, timeout=60)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr == (f"crashlpm inspect: error: {path}, line 3: column 2: value 'nan' "
                           "is not finite\n")


def test_the_installed_script_on_a_terminal_shows_one_line(tmp_path):
    # stdout and stderr on a pty, as in a user's terminal (fit shows progress on a tty)
    pty = pytest.importorskip("pty", reason="pseudo-terminals are POSIX")
    script = Path(sys.executable).with_name("crashlpm")
    if not script.exists():
        pytest.skip(f"no console script beside {sys.executable}")
    path = _broken_csv(tmp_path)
    out = tmp_path / "fit.json"
    out.write_bytes(PREVIOUS)
    master, slave = pty.openpty()
    env = {k: v for k, v in os.environ.items() if k != "CRASHLPM_DEBUG"}
    proc = subprocess.Popen([str(script), "fit", str(path), "--unit", "g", "--mass-kg", "1500",
                             "--speed-kmh", "56", "--out", str(out)], stdin=slave, stdout=slave,
                            stderr=slave, env=env, close_fds=True)
    os.close(slave)
    chunks = []
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # EIO: the other end closed
            break
        if not chunk:
            break
        chunks.append(chunk)
    os.close(master)
    assert proc.wait(timeout=60) == 2
    shown = b"".join(chunks).decode()
    assert "Traceback" not in shown
    assert shown.strip().splitlines() == [
        f"crashlpm fit: error: {path}, line 3: column 2: value 'nan' is not finite"]
    assert out.read_bytes() == PREVIOUS and sorted(p.name for p in tmp_path.iterdir()) == [
        "broken.csv", "fit.json"]


def test_the_cli_suites_run_from_a_fixed_seed():
    for test, n in ((test_commands_on_hostile_test_files, 200),
                    (test_commands_on_hostile_fit_files, 200),
                    (test_report_on_hostile_fit_files, 80)):
        used = test._hypothesis_internal_use_settings
        assert (used.derandomize, used.database, used.max_examples) == (True, None, n)
