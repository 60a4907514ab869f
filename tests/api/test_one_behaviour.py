"""One behaviour per concept: simulate, predict, report and the API run a fit the same way."""

from __future__ import annotations

import json
import shutil
from importlib import resources

import numpy as np
import pytest

import crashlpm
from crashlpm.cli.main import main
from crashlpm.predict.rules import DEFAULT_EXTRAPOLATION, line_ends, line_values
from crashlpm.report.fit_report import build_fit_report


def run_cli(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


KEYS = ("max_crush_m", "peak_accel_g", "time_of_max_crush_s", "rebound_velocity_mps", "asi")


@pytest.fixture(scope="module")
def fit_file(demo_fit, tmp_path_factory):
    return str(demo_fit.save(tmp_path_factory.mktemp("one") / "fit.json"))


def test_simulate_predict_report_and_api_give_the_same_numbers(demo_fit, fit_file, capsys):
    runs = {}
    for name, argv in (("simulate FIT", ["simulate", fit_file, "--speed-kmh", "64"]),
                       ("simulate --params", ["simulate", "--params", fit_file,
                                              "--speeds-kmh", "64"])):
        code, out, err = run_cli(capsys, argv + ["--json"])
        assert code == 0, err
        doc = json.loads(out)
        assert doc["extrapolation"] == DEFAULT_EXTRAPOLATION
        runs[name] = doc["metrics"]
    code, out, err = run_cli(capsys, ["predict", fit_file, "--speed-kmh", "64", "--json"])
    assert code == 0, err
    runs["predict"] = json.loads(out)["rows"][0]
    code, out, err = run_cli(capsys, ["predict", "--params", fit_file, "--speeds-kmh", "64",
                                      "--json"])
    runs["predict --params"] = json.loads(out)["rows"][0]
    rep = build_fit_report(fit_file, speeds_kmh=[64.0])
    rep.close()
    runs["report"] = rep.prediction["rows"][0]
    runs["Fit.predict"] = demo_fit.predict(speeds_kmh=[64]).rows[0].metrics
    from crashlpm.metrics import pulse_metrics

    sim = demo_fit.simulate(speed_kmh=64)
    runs["Fit.simulate"] = pulse_metrics(sim.t, sim.a, v0=64 / 3.6).to_dict()
    ref = runs["predict"]
    for name, m in runs.items():
        for key in KEYS:
            assert m[key] == pytest.approx(ref[key], rel=1e-9), (name, key)


def test_the_report_draws_the_lines_the_model_runs(demo_fit):
    rep = build_fit_report(demo_fit, speeds_kmh=[56.0, 72.0])
    try:
        k_ax, c_ax = rep.figures["characteristics"].axes
        model, p = demo_fit.get_model(), demo_fit.parameters
        for ax, line in ((k_ax, "stiffness"), (c_ax, "damping")):
            u, y = (np.asarray(a) for a in ax.lines[0].get_data())
            run = line_values(model, p, u, line=line, rule=DEFAULT_EXTRAPOLATION)
            assert np.allclose(y, run, rtol=1e-12, atol=0)   # N/m and N*s/m, as the table
            end = next(e for e in line_ends(model, p) if e.line == line and e.prefix == "")
            beyond = u > end.end
            assert beyond.any()
            # linear-floor: beyond the end never below the end value
            assert np.all(y[beyond] >= end.value * (1 - 1e-12))
    finally:
        rep.close()
    assert rep.prediction["extrapolation"] == DEFAULT_EXTRAPOLATION
    assert f"extrapolation (prediction, curves)</th><td class=l>{DEFAULT_EXTRAPOLATION}" \
        in rep.html


def test_a_report_needs_only_the_fit_file(tmp_path, capsys, monkeypatch):
    src = resources.files("crashlpm") / "data" / "demo_test.csv"
    csv = tmp_path / "demo.csv"
    with resources.as_file(src) as p:
        shutil.copyfile(p, csv)
    fit = crashlpm.calibrate(str(csv), "kelvin-linear", channel="vehicle_x_g", unit="g",
                             mass_kg=1500.0, speed_kmh=56.0, settings={"max_generations": 8})
    path = fit.save(tmp_path / "fit.json")
    csv.unlink()                                  # the test is gone
    built = []                                    # the report the command drew

    def keep(*a, **k):
        built.append(build_fit_report(*a, **k))
        return built[-1]

    monkeypatch.setattr("crashlpm.report.fit_report.build_fit_report", keep)
    code, out, err = run_cli(capsys, ["report", str(path), "--out", str(tmp_path / "r.html")])
    assert code == 0, err
    assert "note:" not in out                     # nothing left out
    (rep,) = built
    acc = rep.figures["kinematics"].axes[0]       # closed by the command, its lines kept
    labels = [ln.get_label() for ln in acc.lines]
    assert labels == ["test vehicle_x_g", "model vehicle"]
    t, a = (np.asarray(v) for v in acc.lines[0].get_data())
    assert t.size == len(fit.test_pulse["t_s"]) and a.size == t.size


def test_the_kept_pulse_loses_nothing_visible(demo_fit):
    from crashlpm.analysis import analyze_channel

    full = analyze_channel(crashlpm.open_test("embedded:demo"), 1).pulse.kinematics
    rec = demo_fit.test_pulse
    assert rec["decimation"] > 1                  # smaller than the signal
    for key, y in (("a_mps2", full.a), ("v_mps", full.v), ("x_m", full.x)):
        back = np.interp(full.t, rec["t_s"], rec[key])
        assert np.max(np.abs(back - y)) <= 0.005 * np.ptp(y)


def test_a_hand_written_fit_file_serves_predict_report_and_simulate(tmp_path, capsys):
    hand = {"model": "kelvin-linear", "parameters": {"k": 1.0e6, "c": 2.0e4},
            "mass_kg": 1500.0, "speed_kmh": 56.0}
    path = tmp_path / "hand.json"
    path.write_text(json.dumps(hand), encoding="utf-8")
    for argv in (["predict", str(path), "--json"],
                 ["simulate", "--params", str(path), "--json"],
                 ["report", str(path), "--out", str(tmp_path / "hand.html")]):
        code, _out, err = run_cli(capsys, argv)
        assert code == 0, (argv, err)
    assert (tmp_path / "hand.html").stat().st_size > 10_000
