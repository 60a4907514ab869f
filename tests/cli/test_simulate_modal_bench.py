"""``crashlpm simulate``, ``modal`` and ``bench`` through ``main``."""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_helpers import run_cli, write_input

PIECEWISE = {"k1": 2.0e5, "k2": 6.0e5, "k3": 9.0e5, "k4": 2.0e6, "x1": 0.15, "x2": 0.4,
             "x3": 0.75, "c1": 6.0e4, "c2": 4.0e4, "c3": 1.5e4, "c4": 5.0e3, "v1": 4.0,
             "v2": 9.0, "v3": 15.56}
SEED004 = {"k1": 74681, "c1": 18176, "k2": 45821, "c2": 11196}
METRIC_KEYS = ("max_crush_m", "time_of_max_crush_s", "rebound_velocity_mps", "delta_v_mps",
               "peak_accel_g", "clip3ms_g", "olc_g", "asi", "thiv_kmh", "phd_g")


def test_simulate_json_has_the_contract_keys(tmp_path, capsys):
    params = write_input(tmp_path, "p.json", PIECEWISE)
    code, out, err = run_cli(capsys, ["simulate", "--model", "kelvin-piecewise", "--params", params,
                                   "--mass-kg", "1739", "--speed-kmh", "56", "--json"])
    assert code == 0, err
    doc = json.loads(out)
    assert {"model", "parameters", "metrics", "series"} <= set(doc)
    assert doc["model"] == "kelvin-piecewise" and doc["parameters"] == PIECEWISE
    assert set(METRIC_KEYS) <= set(doc["metrics"])
    s = doc["series"]
    assert set(s) == {"t_s", "x_m", "v_mps", "a_mps2", "force_n"}
    assert len(s["t_s"]) == 2001 and s["t_s"][1] == pytest.approx(1e-4)
    assert s["v_mps"][0] == pytest.approx(56 / 3.6)
    # the metrics are those of the series
    x = np.array(s["x_m"])
    assert doc["metrics"]["max_crush_m"] == pytest.approx(x.max(), rel=1e-3)
    assert doc["flags"] == {"diverged": False, "nonfinite": False, "unphysical": False}


def test_simulate_reads_a_fit_file_and_defaults_from_it(tmp_path, capsys):
    fit = {"model": "kelvin-piecewise", "parameters": PIECEWISE, "mass_kg": 1739.0,
           "speed_kmh": 56.0, "model_options": {"contact": "bilateral"}}
    path = write_input(tmp_path, "fit.json", fit)
    code, out, err = run_cli(capsys, ["simulate", "--params", path, "--json", "--scheme", "rk4",
                                   "--dt", "2e-4", "--duration", "0.1"])
    assert code == 0, err
    doc = json.loads(out)
    assert doc["mass_kg"] == 1739.0 and doc["speed_kmh"] == pytest.approx(56.0)
    assert doc["options"]["contact"] == "bilateral" and doc["scheme"] == "rk4"
    assert len(doc["series"]["t_s"]) == 501
    # --speed-kmh overrides the file
    code, out, _ = run_cli(capsys, ["simulate", "--params", path, "--speed-kmh", "40", "--json"])
    assert code == 0 and json.loads(out)["series"]["v_mps"][0] == pytest.approx(40 / 3.6)


def test_simulate_two_masses_lists_each(tmp_path, capsys):
    params = write_input(tmp_path, "tv.json", {"bk": 8e5, "bc": 2e4, "tk": 4e5, "tc": 1e4})
    code, out, err = run_cli(capsys, ["simulate", "--model", "two-vehicle", "--params", params,
                                   "--mass-kg", "2059.5", "--speed-kmh", "56.5",
                                   "--mass2-kg", "1378", "--speed2-kmh", "55.9", "--json"])
    assert code == 0, err
    doc = json.loads(out)
    masses = doc["series"]["masses"]
    assert [m["name"] for m in masses] == ["bullet", "target"]
    for m in masses:
        assert {"t_s", "x_m", "v_mps", "a_mps2", "force_n", "metrics"} <= set(m)
        assert set(METRIC_KEYS) <= set(m["metrics"])
    p = 2059.5 * np.array(masses[0]["v_mps"]) - 1378 * np.array(masses[1]["v_mps"])
    assert np.ptp(p) < 1e-6 * abs(p[0])         # momentum, through JSON
    assert doc["options"]["variant"] == "linear"


def test_simulate_text_output(tmp_path, capsys):
    params = write_input(tmp_path, "p.json", PIECEWISE)
    code, out, _ = run_cli(capsys, ["simulate", "--model", "kelvin-piecewise", "--params",
                                 params, "--mass-kg", "1739", "--speed-kmh", "72"])
    assert code == 0
    assert "kelvin-piecewise" in out and "at 72 km/h, 1739 kg" in out
    # labelled rows with their units, as predict and metrics print them, not raw keys
    assert "max_crush_m" not in out and "thiv_kmh" not in out
    assert any(line.startswith("max dynamic crush Cm") and line.rstrip().endswith(" m")
               for line in out.splitlines())
    assert any(line.startswith("theoretical head impact velocity THIV")
               and line.rstrip().endswith("km/h") for line in out.splitlines())


def test_simulate_outside_the_calibrated_range_warns_in_predicts_words(tmp_path, capsys):
    fit = write_input(tmp_path, "fit.json", {"model": "kelvin-linear",
                                             "parameters": {"k": 1e6, "c": 2e4},
                                             "mass_kg": 1500.0, "speed_kmh": 56.0})
    code, out, err = run_cli(capsys, ["simulate", "--params", fit, "--speed-kmh", "72"])
    assert code == 0, err
    sim = [line for line in out.splitlines() if line.startswith("warning: ")]
    code, out, err = run_cli(capsys, ["predict", fit, "--speeds-kmh", "72"])
    pred = [line for line in out.splitlines() if line.startswith("warning: ")]
    assert sim == pred and pred[0] == ("warning: 72 km/h: speed outside the calibrated "
                                       "range (54.32-57.68 km/h)")
    code, out, err = run_cli(capsys, ["simulate", "--params", fit, "--speed-kmh", "72",
                                      "--json"])
    assert json.loads(out)["warnings"] == [w.removeprefix("warning: ") for w in pred]
    # inside the range: nothing to warn of
    code, out, err = run_cli(capsys, ["simulate", "--params", fit, "--json"])
    assert json.loads(out)["warnings"] == []


@pytest.mark.parametrize("argv_tail, content, message", [
    (["--model", "kelvin-foo"], PIECEWISE, "unknown model 'kelvin-foo'"),
    (["--model", "kelvin-piecewise"], {k: v for k, v in PIECEWISE.items() if k != "c4"},
     "missing parameter 'c4'"),
    (["--model", "kelvin-linear"], {"k": 1e5, "c": 1.0, "z": 3.0}, "unknown parameter 'z'"),
    (["--model", "kelvin-linear"], '{"k": NaN, "c": 1.0}', "'k' is not finite"),
    (["--model", "kelvin-linear"], '{"k": 1e5, "c": ', "not valid JSON"),
    (["--model", "kelvin-linear", "--option", "colour=red"], {"k": 1e5, "c": 1.0},
     "no option 'colour'"),
    (["--model", "kelvin-piecewise"], dict(PIECEWISE, x2=0.1), "must be greater than x1"),
    (["--model", "occupant"], {"k": 1, "kn": 1, "c": 1, "cn": 1, "rk": 1, "rc": 1},
     "needs --mass2-kg"),
])
def test_simulate_bad_input_exits_2_with_one_line(tmp_path, capsys, argv_tail, content,
                                                  message):
    params = write_input(tmp_path, "bad.json", content)
    code, out, err = run_cli(capsys, ["simulate", "--params", params, "--mass-kg", "1500",
                                   "--speed-kmh", "50"] + argv_tail)
    assert code == 2
    assert out == ""
    assert message in err and len(err.strip().splitlines()) == 1
    if "JSON" in message or "parameter" in message:
        assert "bad.json" in err


def test_simulate_bad_mass_and_missing_file(tmp_path, capsys):
    params = write_input(tmp_path, "p.json", PIECEWISE)
    code, _, err = run_cli(capsys, ["simulate", "--model", "kelvin-piecewise", "--params", params,
                                 "--mass-kg", "0", "--speed-kmh", "56"])
    assert code == 2 and "positive" in err
    code, _, err = run_cli(capsys, ["simulate", "--model", "kelvin-piecewise", "--params",
                                 str(tmp_path / "nope.json"), "--mass-kg", "1", "--speed-kmh",
                                 "56"])
    assert code == 2 and "nope.json" in err
    code, _, err = run_cli(capsys, ["simulate", "--params", params, "--mass-kg", "1",
                                 "--speed-kmh", "56"])
    assert code == 2 and "--model" in err


def test_modal_json_reproduces_seed_004(tmp_path, capsys):
    params = write_input(tmp_path, "smd.json", SEED004)
    code, out, err = run_cli(capsys, ["modal", "--model", "double-smd", "--params", params,
                                   "--mass-kg", str(0.75 * 873), "--mass2-kg",
                                   str(0.25 * 873), "--json"])
    assert code == 0, err
    doc = json.loads(out)
    assert {"A", "eigenvalues", "natural_frequencies_rad_s", "damping_ratios", "num",
            "den"} <= set(doc)
    np.testing.assert_allclose(doc["natural_frequencies_rad_s"],
                               [4.3367, 6.2256, 12.0619, 73.5347], atol=1e-4)
    np.testing.assert_allclose(doc["den"], [1, 96.16, 1818, 1.168e4, 2.395e4], rtol=5e-4)
    assert doc["A"][2][0] == pytest.approx(-184.0428, abs=1e-4)
    assert all(len(e) == 2 and e[1] == 0 for e in doc["eigenvalues"])
    code, out, _ = run_cli(capsys, ["modal", "--model", "double-smd", "--params", params,
                                 "--mass-kg", "654.75", "--mass2-kg", "218.25"])
    assert code == 0 and "73.53" in out and "H(s)" in out
    assert "decay rate" in out and "undamped natural frequencies" in out


def test_modal_json_gives_undamped_natural_frequencies(tmp_path, capsys):
    params = write_input(tmp_path, "smd.json", SEED004)
    code, out, err = run_cli(capsys, ["modal", "--model", "double-smd", "--params", params,
                                   "--mass-kg", str(0.75 * 873), "--mass2-kg",
                                   str(0.25 * 873), "--json"])
    assert code == 0, err
    doc = json.loads(out)
    np.testing.assert_allclose(doc["undamped_natural_frequencies_rad_s"], [8.6656, 17.8577],
                               atol=1e-4)
    code, out, _ = run_cli(capsys, ["modal", "--model", "double-smd", "--params", params,
                                 "--mass-kg", "654.75", "--mass2-kg", "218.25"])
    assert code == 0 and "8.66556, 17.8577 rad/s" in out


def test_modal_rejects_other_models_and_missing_mass(tmp_path, capsys):
    params = write_input(tmp_path, "p.json", PIECEWISE)
    code, _, err = run_cli(capsys, ["modal", "--model", "kelvin-piecewise", "--params", params,
                                 "--mass-kg", "1500"])
    assert code == 2 and "double-smd" in err
    smd = write_input(tmp_path, "smd.json", SEED004)
    code, _, err = run_cli(capsys, ["modal", "--model", "double-smd", "--params", smd,
                                 "--mass-kg", "600"])
    assert code == 2 and "--mass2-kg" in err


def test_bench_json_reports_both_rates(capsys):
    code, out, err = run_cli(capsys, ["bench", "--json", "--population", "16", "--min-time",
                                   "0.05"])
    assert code == 0, err
    doc = json.loads(out)
    assert doc["model"] == "kelvin-piecewise" and doc["population"] == 16
    assert doc["samples"] == 1501 and doc["dt_s"] == pytest.approx(1e-4)
    assert set(doc) == {"model", "scheme", "population", "samples", "dt_s",
                        "steps_per_second", "steps_per_second_median",
                        "python_steps_per_second", "ratio", "python_sets",
                        "objective_rel_diff", "first_call_s", "repeats", "pinned_cpu",
                        "numba_version", "cpu", "options", "relative_to_single",
                        "single_vehicle_steps_per_second"}
    assert doc["scheme"] == "verlet" and doc["repeats"] >= 5 and doc["python_sets"] >= 1
    # the best call is at least as fast as the median one
    assert doc["steps_per_second"] >= doc["steps_per_second_median"] > 0
    assert doc["ratio"] == pytest.approx(doc["steps_per_second"]
                                         / doc["python_steps_per_second"])
    # both rates are measured in the same run, so load slows both alike: the compiled
    # kernel (typically some hundred times faster) beats the plain loop by a wide margin
    assert doc["ratio"] > 10
    # the plain loop and the kernel computed the same objective
    assert doc["objective_rel_diff"] < 1e-9
