"""What `crashlpm fit` prints: its help in groups with examples, the rating, the
permanent set, the metrics the model misses, each warning once on a terminal."""

from __future__ import annotations

import json
import sys

import pytest

from crashlpm.calibrate.verdict import MISS_TOLERANCE, missed_metrics
from crashlpm.cli.main import main

QUICK = ["--model", "kelvin-linear", "--settings", "max_generations=4", "--quiet"]


@pytest.fixture(scope="module")
def quick_fit(tmp_path_factory):
    """A short kelvin-linear fit of the demo: its summary and its file."""
    import contextlib
    import io

    out = tmp_path_factory.mktemp("summary") / "fit.json"
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(["fit", "embedded:demo", "--channel", "1", "--static-crush-m", "0.55",
                     *QUICK, "--out", str(out)])
    assert code == 0, stderr.getvalue()
    return stdout.getvalue(), json.loads(out.read_text())


def test_help_is_grouped_and_ends_with_examples(capsys):
    assert main(["fit", "--help"]) == 0
    text = capsys.readouterr().out
    heads = ["the test(s): what is read and how it is conditioned:", "the model:",
             "the search:", "output:"]
    at = [text.index("\n" + h + "\n") for h in heads]
    assert at == sorted(at)
    test_part = text[at[0]:at[1]]
    assert "--channel" in test_part and "--filter2" in test_part and "--optimizer" not in test_part
    assert "--optimizer" in text[at[2]:at[3]] and "--out" in text[at[3]:]
    tail = text.rstrip().splitlines()
    assert tail[-3] == "examples:" and all(ln.startswith("  $ crashlpm fit ") for ln in tail[-2:])


def test_the_summary_prints_the_rating_and_the_permanent_set(quick_fit):
    text, data = quick_fit
    r = data["iso18571"]
    assert f"ISO/TS 18571 rating {r['overall']:.3f} (corridor {r['corridor']:.3f}" in text
    row = next(ln for ln in text.splitlines() if ln.startswith("permanent crush (m)"))
    assert row.split()[3] == "0.55"            # the measured static crush, test column


def test_the_summary_names_each_metric_the_model_misses(quick_fit):
    text, data = quick_fit
    misses = missed_metrics(data["metrics_test"], data["metrics_model"])
    lines = [ln for ln in text.splitlines() if ln.startswith("missed: ")]
    assert len(lines) == len(misses) >= 1       # kelvin-linear cannot keep the set
    assert any(ln.startswith("missed: permanent crush (m) model") for ln in lines)
    assert all("off by more than the fit's tolerance (10% of the test's value" in ln
               for ln in lines)


def test_a_metric_within_the_tolerance_or_its_floor_is_not_missed():
    test = {"max_crush_m": 0.700, "time_of_max_crush_s": 0.070, "peak_accel_g": 30.0}
    close = {"max_crush_m": 0.700 * (1 + 0.9 * MISS_TOLERANCE),
             "time_of_max_crush_s": 0.0715, "peak_accel_g": 30.5}
    assert missed_metrics(test, close) == []
    far = dict(close, max_crush_m=0.700 * (1 + 1.1 * MISS_TOLERANCE))
    (m,) = missed_metrics(test, far)
    assert m["key"] == "max_crush_m" and m["allowed"] == pytest.approx(0.07)
    # a small value: the floor (1 g) decides, not 10 % of 2 g
    assert missed_metrics({"peak_accel_g": 2.0}, {"peak_accel_g": 2.9}) == []


def test_each_warning_is_printed_once_on_a_terminal(tmp_path, capsys, monkeypatch):
    argv = ["fit", "embedded:demo", "--channel", "1", *QUICK, "--bounds", "k=1e5:2e5",
            "--out", str(tmp_path / "f.json")]
    monkeypatch.setattr(sys.stdout, "isatty", lambda: True)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert main(argv) == 0
    out, err = capsys.readouterr()
    warnings = json.loads((tmp_path / "f.json").read_text())["warnings"]
    assert warnings                                   # k at its bound
    for w in warnings:
        assert (out + err).count(w) == 1
    monkeypatch.undo()
    assert main(argv) == 0                           # output to a file: stderr has them too
    out, err = capsys.readouterr()
    for w in warnings:
        assert out.count(w) == 1 and err.count(f"crashlpm fit: warning: {w}") == 1


def test_an_average_says_which_spread_is_raw_and_which_conditioned(capsys):
    from crashlpm.cli.fit_summary import _print_averages

    avg = {"channels": [93, 94], "max_crush_m": [0.74, 0.76],
           "spread": {"rms_between_g": 9.0, "max_abs_diff_g": 104.5},
           "spread_conditioned": {"rms_between_g": 1.5, "max_abs_diff_g": 3.2}}
    _print_averages({"provenance": {"path": "v10146", "average": avg}})
    line = capsys.readouterr().out
    assert ("rms difference between them 1.5 g conditioned (9 g raw), largest from the mean "
            "3.2 g conditioned (104.5 g raw)") in line


def test_messages_are_spelt_as_on_the_command_line(tmp_path, capsys):
    from importlib import resources

    src = resources.files("crashlpm") / "data" / "demo_test.csv"
    with resources.as_file(src) as csv:
        code = main(["fit", str(csv), "--channel", "1", "--unit", "g", "--speed-kmh", "56",
                     *QUICK, "--out", str(tmp_path / "f.json")])
    err = capsys.readouterr().err
    assert code == 2 and "give --mass-kg" in err and "mass_kg" not in err
