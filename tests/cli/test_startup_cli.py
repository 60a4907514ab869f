"""What a command imports before it works: help and bad input stay light."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from crashlpm.cli.main import COMMANDS, build_parser, command_of

HEAVY = ("numpy", "scipy", "numba", "matplotlib", "pymoo", "cma", "dask", "distributed")


def _probe(body: str) -> dict:
    code = ("import contextlib, io, json, sys\nfrom crashlpm.cli.main import main\n"
            "out = {}\n" + body +
            f"\nout['heavy'] = sorted(m for m in {HEAVY!r} if m in sys.modules)\nprint(json.dumps(out))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_help_of_crashlpm_and_of_every_command_imports_no_numeric_library():
    body = (f"for argv in [['--help']] + [[c, '--help'] for c in {list(COMMANDS)!r}]:\n"
            "    with contextlib.redirect_stdout(io.StringIO()) as buf:\n"
            "        out[' '.join(argv)] = [main(argv), len(buf.getvalue())]\n")
    out = _probe(body)
    assert out.pop("heavy") == []
    assert all(code == 0 and length > 200 for code, length in out.values()), out


@pytest.mark.parametrize("argv, message", [
    (["fit", "{tmp}/no-test", "--channel", "1", "--out", "{tmp}/f.json"], "no such file or folder"),
    (["fit", "embedded:demo", "{tmp}/no-test", "--channel", "1", "--out", "{tmp}/f.json"],
     "no such file or folder"),
    (["metrics", "{tmp}/no-test.csv", "--channel", "1"], "no such file or folder"),
    (["predict", "{tmp}/no-fit.json", "--speeds-kmh", "40"], "no such parameter file"),
    (["simulate", "--params", "{tmp}/no-fit.json", "--speed-kmh", "40"], "no such parameter file"),
])
def test_a_missing_input_is_reported_before_scipy_and_numba_load(tmp_path, argv, message):
    argv = [a.format(tmp=tmp_path) for a in argv]
    body = ("with contextlib.redirect_stderr(io.StringIO()) as err:\n"
            f"    out['code'] = main({argv!r})\nout['err'] = err.getvalue()\n")
    out = _probe(body)
    assert out["code"] == 2
    assert out["err"].count("\n") == 1 and message in out["err"] and str(tmp_path) in out["err"]
    assert not {"scipy", "numba", "matplotlib", "pymoo"} & set(out["heavy"]), out["heavy"]
    assert not list(tmp_path.iterdir())


def test_the_command_is_the_first_argument_that_is_not_an_option():
    assert command_of(["fit", "x", "--channel", "1"]) == "fit"
    assert command_of(["--version"]) is None
    assert command_of(["--help", "predict"]) == "predict"
    assert command_of(["fitt", "x"]) is None and command_of([]) is None


def test_a_parser_of_one_command_knows_every_command_by_name():
    parser = build_parser("metrics")
    assert parser.parse_args(["metrics", "embedded:demo", "--channel", "1"]).command == "metrics"
    with pytest.raises(SystemExit):
        build_parser().parse_args(["nonsense"])
    # the others are there for argparse's usage, with no options of their own
    assert parser.parse_args(["predict"]).command == "predict"


@pytest.mark.slow
def test_a_fit_imports_neither_plotting_nor_scipy_stats_nor_scipy_signal(tmp_path):
    body = ("with contextlib.redirect_stdout(io.StringIO()):\n"
            "    out['code'] = main(['fit', 'embedded:demo', '--channel', '1', '--out', {!r}])\n"
            "out['more'] = sorted(m for m in ('scipy.stats', 'scipy.signal', 'scipy.interpolate', "
            "'dtwalign', 'seaborn', 'pandas') if m in sys.modules)\n"
            ).format(str(tmp_path / "fit.json"))
    out = _probe(body)
    assert out["code"] == 0 and (tmp_path / "fit.json").is_file()
    assert out["more"] == [] and not {"matplotlib", "pymoo", "cma"} & set(out["heavy"])
    assert {"numpy", "scipy", "numba"} <= set(out["heavy"])


def _entry(args: list[str], *, prelude: str = "", **kw) -> subprocess.CompletedProcess:
    code = prelude + "from crashlpm.cli.main import entry; entry()"
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                          timeout=120, **kw)


def test_the_console_entry_runs_the_exit_handlers_flushes_and_keeps_the_exit_code():
    bye = "import atexit; atexit.register(lambda: print('exit handler ran', flush=True)); "
    ok = _entry(["--version"], prelude=bye)
    assert ok.returncode == 0 and ok.stdout.splitlines() == [
        ok.stdout.splitlines()[0], "exit handler ran"]
    assert ok.stdout.startswith("crashlpm ")
    bad = _entry(["fit", "--no-such-option"], prelude=bye)
    assert bad.returncode == 2 and bad.stdout == "exit handler ran\n"
    assert bad.stderr.count("\n") == 1


def test_the_console_entry_into_a_closed_pipe_says_nothing():
    proc = subprocess.Popen([sys.executable, "-c",
                             "from crashlpm.cli.main import entry; entry()", "--help"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()           # the reader went away (``crashlpm --help | head -0``)
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0 and "Traceback" not in err and "Exception" not in err
