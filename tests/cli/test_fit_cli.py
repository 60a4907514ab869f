"""``crashlpm fit`` through main(argv): the fit file, the summary, bad input."""

from __future__ import annotations

import contextlib
import io
import json
import re
import shutil
from importlib import resources

import pytest

from crashlpm.cli.main import main
from crashlpm.io import load_demo
from crashlpm.metrics import METRIC_KEYS

DEMO = ["fit", "embedded:demo", "--channel", "1", "--quiet"]


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def demo_fit(tmp_path_factory):
    """The kelvin-piecewise fit of the embedded test: (fit file content, stdout, folder)."""
    folder = tmp_path_factory.mktemp("fit") / "new" / "dir"  # parents are created
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main([*DEMO, "--model", "kelvin-piecewise", "--out", str(folder / "fit.json")])
    assert code == 0, err.getvalue()
    # stderr holds only warnings about the fit (a parameter at a bound, the search's limit)
    assert all(ln.startswith("crashlpm fit: warning:") for ln in err.getvalue().splitlines())
    return json.loads((folder / "fit.json").read_text(encoding="utf-8")), out.getvalue(), folder


def test_fit_writes_only_the_fit_file(demo_fit):
    d, _, folder = demo_fit
    assert sorted(p.name for p in folder.iterdir()) == ["fit.json"]  # no temporary left
    assert d["model"] == "kelvin-piecewise" and d["optimizer"] == "de+lsq" and d["seed"] == 0
    assert d["mass_kg"] == 1500.0 and d["speed_kmh"] == pytest.approx(56.0)
    assert d["provenance"]["path"] == "embedded:demo" and d["provenance"]["channel"] == 1
    # the demo's reference model (richer than the fitted one) has a noise-free body
    # crush in the package metadata: the fitted model's Cm and tm are close to it
    ref = load_demo().metadata["reference"]
    mm = d["metrics_model"]
    assert mm["max_crush_m"] == pytest.approx(ref["max_body_crush_m"], abs=0.01)
    assert mm["time_of_max_crush_s"] == pytest.approx(ref["time_of_max_body_crush_s"], abs=0.002)


def test_summary_reports_the_fit_file(demo_fit):
    d, out, folder = demo_fit
    lines = out.strip().splitlines()
    m = re.match(r"kelvin-piecewise fitted with de\+lsq \(seed 0\): cost (\S+), (\d+) evaluations, "
                 r"(\S+) s \((\S+) s in the kernel\), (\w+)$", lines[0])
    assert m, lines[0]
    assert float(m.group(1)) == pytest.approx(d["cost"], rel=1e-5)
    assert int(m.group(2)) == d["nfev"]
    assert float(m.group(3)) == pytest.approx(d["elapsed_s"], abs=0.006)
    assert float(m.group(4)) == pytest.approx(d["kernel_s"], abs=0.006)
    assert m.group(5) == d["termination"]
    cm_row = next(line for line in lines if line.startswith("Cm (m)")).split()
    assert float(cm_row[2]) == pytest.approx(d["metrics_test"]["max_crush_m"], rel=1e-3)
    assert float(cm_row[3]) == pytest.approx(d["metrics_model"]["max_crush_m"], rel=1e-3)
    assert lines[-1] == f"fit written to {folder / 'fit.json'}"


def test_json_prints_the_fit_file(tmp_path, capsys):
    out = tmp_path / "fit.json"
    code, text, err = run(capsys, *DEMO, "--seed", 2, "--optimizer", "cmaes",
                          "--settings", "maxiter=30", "--out", out, "--json")
    printed = json.loads(text)
    # stopped at its 30 generations, not by its own convergence test: scipy's success
    # False, status 1; its run is usable, so it is a fit (exit 0) whose warnings say so
    assert (code, printed["success"], printed["status"]) == (0, False, 1), err
    assert any("stopped at its limit" in w for w in printed["warnings"])
    assert printed == json.loads(out.read_text(encoding="utf-8"))
    assert printed["seed"] == 2 and printed["optimizer"] == "cmaes"
    assert printed["optimizer_settings"][0]["maxiter"] == 30
    assert printed["generations"] <= 30


def test_csv_input_gives_the_embedded_fit(demo_fit, tmp_path, capsys):
    """The embedded test is a CSV: read from disk with --unit, --mass-kg and
    --speed-kmh it gives the same samples, hence bitwise the same fit."""
    src = resources.files("crashlpm") / "data" / "demo_test.csv"
    csv = tmp_path / "demo.csv"
    with resources.as_file(src) as p:
        shutil.copyfile(p, csv)
    out = tmp_path / "fit.json"
    code, _, err = run(capsys, "fit", csv, "--channel", "vehicle_x_g", "--unit", "g",
                       "--mass-kg", 1500, "--speed-kmh", 56, "--quiet", "--out", out,
                       "--model", "kelvin-piecewise")
    assert code == 0, err
    d = json.loads(out.read_text(encoding="utf-8"))
    assert d["parameters"] == demo_fit[0]["parameters"] and d["cost"] == demo_fit[0]["cost"]
    assert d["provenance"]["format"] == "csv"
    # without the mass a CSV cannot be fitted
    code, _, err = run(capsys, "fit", csv, "--channel", "1", "--unit", "g", "--speed-kmh", 56,
                       "--out", tmp_path / "other.json")
    assert code == 2 and "give --mass-kg" in err and not (tmp_path / "other.json").exists()


def test_default_model_is_front_structure():
    import argparse

    from crashlpm.calibrate.defaults import DEFAULT_MODEL
    from crashlpm.cli.fit import add_parser

    p = add_parser(argparse.ArgumentParser().add_subparsers())
    assert DEFAULT_MODEL == "front-structure"
    assert p.get_default("model") == "front-structure"
    assert "front-structure (default" in " ".join(p.format_help().split())


BAD = [
    (["--model", "nope"], "unknown model 'nope'"),
    (["--optimizer", "nope"], "unknown optimizer 'nope'"),
    (["--optimizer", "de+ga"], "polish after '+'"),
    (["--objective", "nope"], "unknown objective 'nope'"),
    (["--window", "5:6"], "window 5..6 s is outside the signal"),
    (["--window", "nowhere"], "unknown window 'nowhere'"),
    (["--model", "kelvin-piecewise", "--bounds", "k1=5:1"],
     "bounds of 'k1' contradict each other"),
    (["--model", "kelvin-piecewise", "--bounds", "x2=0.9:1.0"],
     "contradict the breakpoint order"),
    (["--bounds", "k1=5"], "expected LOWER:UPPER"),
    (["--fix", "q=1"], "unknown parameter 'q'"),
    (["--channel2", "2"], "has one body: --channel2 does not apply"),
    (["--channel", "9"], "embedded:demo: no channel 9"),
    (["--settings", "foo=1"], "unknown setting 'foo'"),
    (["--settings", "popsize=0"], "popsize must be an integer >= 1"),
    (["--settings", "maxiter=abc"], "expected a number"),
    (["--seed", "-1"], "seed must be a non-negative integer"),
]


@pytest.mark.parametrize("extra, needle", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_exits_2_and_leaves_no_output(extra, needle, tmp_path, capsys):
    out = tmp_path / "fit.json"
    code, text, err = run(capsys, *DEMO, *extra, "--out", out)
    assert code == 2
    assert text == ""
    assert len(err.strip().splitlines()) == 1 and err.startswith("crashlpm fit: error: ")
    assert needle in err
    assert list(tmp_path.iterdir()) == []
    # an existing output file is left as it was
    out.write_text("old content\n", encoding="utf-8")
    code, _, err2 = run(capsys, *DEMO, *extra, "--out", out)
    assert code == 2 and err2 == err
    assert out.read_text(encoding="utf-8") == "old content\n"
    assert [p.name for p in tmp_path.iterdir()] == ["fit.json"]


def test_missing_out_is_a_usage_error(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, text, err = run(capsys, *DEMO)
    assert code == 2 and text == ""
    assert err.strip() == "crashlpm fit: error: the following arguments are required: --out"
    assert list(tmp_path.iterdir()) == []


def test_occupant_fit_from_the_demo_has_both_bodies(tmp_path, capsys):
    out = tmp_path / "occ.json"
    # the papers' elastic cubic form (the demo's reference model), not the fit default
    code, _text, err = run(capsys, *DEMO, "--channel2", 2, "--model", "occupant",
                          "--option", "variant=cubic", "--mass2-kg", 75, "--out", out)
    assert code == 0, err
    d = json.loads(out.read_text(encoding="utf-8"))
    assert d["model"] == "occupant" and d["mass2_kg"] == 75.0
    assert set(d["parameters"]) == {"k", "kn", "c", "cn", "rk", "rc"}
    assert d["provenance"]["channel2"] == 2
    assert d["provenance"]["channel2_name"] == "occupant_chest_x_g"
    for key in METRIC_KEYS:
        for part in ("metrics_test", "metrics_model", "metrics_test2", "metrics_model2"):
            assert key in d[part], (part, key)
    # the vehicle's crush is matched as by the one-body fit (measured 0.2 cm)
    assert d["metrics_model"]["max_crush_m"] == pytest.approx(
        d["metrics_test"]["max_crush_m"], abs=0.01)
    # the occupant travels further than the vehicle (slack, then the belt stretches),
    # in the test and in the model
    assert d["metrics_test2"]["max_crush_m"] > d["metrics_test"]["max_crush_m"] + 0.1
    assert d["metrics_model2"]["max_crush_m"] > d["metrics_model"]["max_crush_m"] + 0.1
    # nsse over two bodies: six normalised squared errors, together below 5 %
    assert 0 < d["cost"] < 0.05
    # the occupant's mass may come from the test's metadata (75 kg in the demo)
    out2 = tmp_path / "occ2.json"
    code, _, err = run(capsys, *DEMO, "--channel2", 2, "--model", "occupant",
                       "--option", "variant=cubic", "--out", out2)
    assert code == 0, err
    assert json.loads(out2.read_text(encoding="utf-8"))["parameters"] == d["parameters"]
